// report.md, results.json and the SVG plots of the paper-tables experiment.
#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <ctime>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>

#include "g2n/experiments/paper_tables.hpp"
#include "g2n/io/svg.hpp"

namespace g2n::experiments {

namespace {

using json = nlohmann::json;
namespace fs = std::filesystem;

std::string format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string format(const char* fmt, ...) {
  char buf[1024];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

std::string pct(double fraction) { return format("%.1f %%", 100.0 * fraction); }

double improvement(double baseline, double ours) {
  return baseline > 0.0 ? (baseline - ours) / baseline : 0.0;
}

std::vector<const eval::EvalReport*> reportsOf(const PaperTablesResult& r, eval::Environment kind,
                                               RelationSource source) {
  std::vector<const eval::EvalReport*> out;
  for (const auto& e : r.environments) {
    if (e.kind == kind) out.push_back(&e.reports.at(source));
  }
  return out;
}

std::string utcNow() {
  const std::time_t t = std::time(nullptr);
  char buf[64];
  std::strftime(buf, sizeof(buf), "%Y-%m-%d %H:%M UTC", std::gmtime(&t));
  return buf;
}

// Pooled per-class mean errors over environments: class -> (count, sum).
using Pool = std::map<std::string, std::pair<std::size_t, double>>;
void addStats(Pool& pool, const std::string& name, const eval::ErrorStats& s) {
  if (s.count == 0) return;
  auto& p = pool[name];
  p.first += s.count;
  p.second += s.mean * double(s.count);
}

struct Series {
  std::string name;
  std::string colour;
  std::vector<std::optional<double>> values;  // one per category
};

io::SvgStyle filled(const std::string& colour) {
  io::SvgStyle style;
  style.fill = colour;
  style.stroke = "none";
  return style;
}

io::SvgStyle gridStyle() {
  io::SvgStyle style;
  style.stroke = "#dddddd";
  return style;
}

// A grouped bar chart.
void barChart(const fs::path& file, const std::string& title, const std::string& y_label,
              const std::vector<std::string>& categories, const std::vector<Series>& series,
              std::optional<double> y_max_fixed) {
  const double group_w = std::max(40.0, 14.0 * double(series.size()) + 16.0);
  const double left = 70, right = 20, top = 50, bottom = 130;
  const double width = std::max(480.0, left + right + group_w * double(categories.size()));
  const double height = 420;
  io::SvgDocument svg(width, height);
  svg.setBackground("white");
  svg.setTitle(title);
  double y_max = 0.0;
  for (const auto& s : series) {
    for (const auto& v : s.values) {
      if (v) y_max = std::max(y_max, *v);
    }
  }
  y_max = y_max_fixed.value_or(y_max > 0.0 ? y_max * 1.1 : 1.0);
  const double plot_w = width - left - right, plot_h = height - top - bottom;
  const io::SvgDocument::Frame frame(0.0, 0.0, double(categories.size()), y_max, left, top, plot_w,
                                     plot_h, false);
  svg.text(width / 2, 24, title, {.size = 15, .anchor = io::SvgAnchor::kMiddle, .bold = true});
  // Axes and grid.
  for (int i = 0; i <= 5; ++i) {
    const double v = y_max * i / 5.0;
    svg.line(left, frame.y(v), left + plot_w, frame.y(v), gridStyle());
    svg.text(left - 6, frame.y(v) + 4, format("%.2f", v),
             {.size = 10, .anchor = io::SvgAnchor::kEnd});
  }
  svg.line(left, top, left, top + plot_h);
  svg.line(left, top + plot_h, left + plot_w, top + plot_h);
  svg.text(18, top + plot_h / 2, y_label,
           {.size = 11, .anchor = io::SvgAnchor::kMiddle, .rotate_deg = -90});
  const double bar_w = (frame.scaleX() - 16.0) / double(std::max<std::size_t>(1, series.size()));
  for (std::size_t c = 0; c < categories.size(); ++c) {
    const double x0 = frame.x(double(c)) + 8.0;
    for (std::size_t s = 0; s < series.size(); ++s) {
      const auto& v = series[s].values[c];
      if (!v) continue;
      const double y = frame.y(std::min(*v, y_max));
      svg.rect(x0 + bar_w * double(s), y, bar_w * 0.9, top + plot_h - y, filled(series[s].colour));
    }
    const double cx = frame.x(double(c) + 0.5);
    svg.text(cx, top + plot_h + 12, categories[c],
             {.size = 10, .anchor = io::SvgAnchor::kEnd, .rotate_deg = -40});
  }
  // Legend.
  double lx = left;
  for (const auto& s : series) {
    svg.rect(lx, height - 22, 12, 12, filled(s.colour));
    svg.text(lx + 16, height - 12, s.name, {.size = 11});
    lx += 24 + 7.0 * double(s.name.size());
  }
  svg.save(file);
}

}  // namespace

std::vector<fs::path> writePaperTablesPlots(const PaperTablesResult& r, const fs::path& dir) {
  fs::create_directories(dir);
  std::vector<fs::path> out;
  // Centroid error per class, pooled over the environments.
  Pool single, fused;
  for (const auto& e : r.environments) {
    const auto& rep = e.fused();
    for (const auto& [name, c] : rep.objects.per_class) addStats(fused, name, c.error);
    if (rep.single_image) {
      for (const auto& [name, s] : rep.single_image->per_class) addStats(single, name, s);
    }
  }
  std::vector<std::string> classes;
  for (const auto& [name, p] : fused) classes.push_back(name);
  for (const auto& [name, p] : single) {
    if (!fused.count(name)) classes.push_back(name);
  }
  std::sort(classes.begin(), classes.end());
  auto meanOf = [](const Pool& pool, const std::string& name) -> std::optional<double> {
    const auto it = pool.find(name);
    if (it == pool.end() || it->second.first == 0) return std::nullopt;
    return it->second.second / double(it->second.first);
  };
  Series s_single{"single image", "#ff7f0e", {}}, s_fused{"Graph2Nav (fused)", "#1f77b4", {}};
  for (const auto& c : classes) {
    s_single.values.push_back(meanOf(single, c));
    s_fused.values.push_back(meanOf(fused, c));
  }
  const fs::path f1 = dir / "object_error_per_class.svg";
  barChart(f1, "Object centroid error per class (all environments)", "mean error (m)", classes,
           {s_single, s_fused}, std::nullopt);
  out.push_back(f1);

  // Relation accuracy per predicate: the 2D baseline and each relation source.
  std::map<std::string, std::pair<std::size_t, double>> base;  // predicate -> (n, sum of acc)
  std::map<RelationSource, std::map<std::string, std::pair<std::size_t, std::size_t>>> variant;
  // Every series on the same relations: the co-observed ones (Table II's set).
  for (const auto& e : r.environments) {
    for (const auto& [source, rep] : e.reports) {
      if (!rep.single_frame_2d) continue;
      for (const auto& [index, acc] : rep.single_frame_2d->per_relation_accuracy) {
        const auto& outcome = rep.relations.outcomes.at(index);
        auto& v = variant[source][outcome.gt.predicate_name];
        ++v.first;
        if (outcome.correct) ++v.second;
      }
    }
    const auto& rep = e.fused();
    if (rep.single_frame_2d) {
      for (const auto& [index, acc] : rep.single_frame_2d->per_relation_accuracy) {
        auto& b = base[rep.relations.outcomes[index].gt.predicate_name];
        ++b.first;
        b.second += acc;
      }
    }
  }
  std::set<std::string> predicate_set;
  for (const auto& [source, m] : variant) {
    for (const auto& [name, v] : m) predicate_set.insert(name);
  }
  const std::vector<std::string> predicates(predicate_set.begin(), predicate_set.end());
  Series s_base{"single 2D graph", "#ff7f0e", {}};
  std::vector<Series> series;
  for (const auto& p : predicates) {
    const auto it = base.find(p);
    s_base.values.push_back(it == base.end() ? std::nullopt
                                             : std::optional(it->second.second / it->second.first));
  }
  series.push_back(s_base);
  const std::map<RelationSource, std::pair<std::string, std::string>> names = {
      {RelationSource::k2d, {"voted 2D (--relations 2d)", "#2ca02c"}},
      {RelationSource::k3d, {"3D geometry (--relations 3d)", "#9467bd"}},
      {RelationSource::kFused, {"Graph2Nav (fused)", "#1f77b4"}}};
  for (const auto source : {RelationSource::k2d, RelationSource::k3d, RelationSource::kFused}) {
    Series s{names.at(source).first, names.at(source).second, {}};
    for (const auto& p : predicates) {
      const auto vit = variant.find(source);
      std::optional<double> v;
      if (vit != variant.end()) {
        const auto pit = vit->second.find(p);
        if (pit != vit->second.end() && pit->second.first > 0) {
          v = double(pit->second.second) / double(pit->second.first);
        }
      }
      s.values.push_back(v);
    }
    series.push_back(s);
  }
  const fs::path f2 = dir / "relation_accuracy_per_predicate.svg";
  barChart(f2, "Relation accuracy per predicate (all environments, relations seen together)",
           "accuracy", predicates, series, 1.0);
  out.push_back(f2);
  return out;
}

std::string paperTablesMarkdown(const PaperTablesResult& r) {
  const auto& o = r.options;
  std::string s;
  s += "# Graph2Nav accuracy tables, reproduced on simulated environments\n\n";
  const std::string length_flag = o.length_m ? format(" --length-m %g", *o.length_m) : "";
  const std::string mode = o.length_m ? format("every trajectory %g m", *o.length_m)
                           : o.quick  ? std::string("quick (short trajectories)")
                                      : std::string("full-length trajectories");
  s += format(
      "`graph2nav paper-tables --out %s%s%s --seed %llu` — %s, noise profile `%s`, "
      "%s; %.0f s in all.\n\n",
      o.out_dir.string().c_str(), o.quick ? " --quick" : "", length_flag.c_str(),
      static_cast<unsigned long long>(o.seed), utcNow().c_str(), o.noise.c_str(), mode.c_str(),
      r.seconds);
  s += "Protocol: docs/RESULTS.md. Objects evaluated: " +
       std::string(eval::toString(o.eval.selection)) +
       " objects in view of the trajectory; matching gate " +
       (o.eval.gate_m ? format("%.2f m", *o.eval.gate_m)
                      : format("%.1f m indoors / %.1f m outdoors", o.eval.gate_indoor_m,
                               o.eval.gate_outdoor_m)) +
       ".\n\n";

  s += "## Environments\n\n";
  s += "| | world | sensor | 2D noise profile | voxel (m) | path (m) | keyframes | loop closures | "
       "GT objects evaluated | GT relations evaluated "
       "|\n|---|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : r.environments) {
    const auto& f = e.fused();
    s += format("| %s | %s | %s | %s | %.3f | %.0f | %zu | %zu | %zu | %zu |\n",
                e.environment.label.c_str(), e.environment.world.c_str(),
                std::string(toString(e.environment.sensor)).c_str(), e.noise.c_str(),
                e.voxel_size_m, e.simulation.length_m, e.simulation.keyframes,
                e.simulation.loop_closures, f.objects.gt_objects, f.relations.gt_relations);
  }

  s += "\n## Table I — object centroid error (m, lower is better)\n\n|  |";
  for (const auto& e : r.environments) s += " " + e.environment.label + " |";
  s += "\n|---|";
  for (std::size_t i = 0; i < r.environments.size(); ++i) s += "---|";
  s += "\n";
  auto row = [&](const std::string& name,
                 const std::function<std::string(const EnvironmentResult&)>& f) {
    // Appended piece by piece: "| " + name trips GCC 12's false -Wrestrict.
    s += "| ";
    s += name;
    s += " |";
    for (const auto& e : r.environments) {
      s += " ";
      s += f(e);
      s += " |";
    }
    s += "\n";
  };
  row("Single image (paper)",
      [](const auto& e) { return format("%.4f", e.environment.paper_single_image_m); });
  row("Graph2Nav (paper)",
      [](const auto& e) { return format("%.4f", e.environment.paper_graph2nav_m); });
  row("Improvement (paper)", [](const auto& e) {
    return pct(improvement(e.environment.paper_single_image_m, e.environment.paper_graph2nav_m));
  });
  row("**Single image (ours)**", [](const auto& e) {
    const auto& si = e.fused().single_image;
    return si ? format("%.4f (%zu obj)", si->centroid_error.mean, si->objects) : std::string("-");
  });
  row("**Graph2Nav fused (ours)**", [](const auto& e) {
    return format("%.4f (%zu obj)", e.fused().objects.centroid_error.mean,
                  e.fused().objects.matched);
  });
  row("**Improvement (ours)**", [](const auto& e) {
    const auto& f = e.fused();
    return f.single_image ? pct(improvement(f.single_image->centroid_error.mean,
                                            f.objects.centroid_error.mean))
                          : std::string("-");
  });
  row("paired objects: single / fused", [](const auto& e) {
    const auto& f = e.fused();
    return format("%.3f / %.3f (%zu)", f.paired_single_image_error_m, f.paired_graph_error_m,
                  f.paired_objects);
  });
  row("median error: single / fused", [](const auto& e) {
    const auto& f = e.fused();
    return format("%.3f / %.3f", f.single_image ? f.single_image->centroid_error.median : 0.0,
                  f.objects.centroid_error.median);
  });
  row("object precision / recall (fused)", [](const auto& e) {
    return pct(e.fused().objects.precision) + " / " + pct(e.fused().objects.recall);
  });
  row("class accuracy of matches (fused)",
      [](const auto& e) { return pct(e.fused().objects.class_accuracy); });

  s += "\n## Table II — relation accuracy (%, higher is better; environments pooled)\n\n";
  s += "| | Indoor | Outdoor |\n|---|---|---|\n";
  const auto in_paper = paperRelationRow(eval::Environment::kIndoor);
  const auto out_paper = paperRelationRow(eval::Environment::kOutdoor);
  s += format("| 2D graph (paper) | %.2f %% (%d/%d) | %.2f %% (%d/%d) |\n",
              in_paper.single_2d_percent, in_paper.single_2d_correct, in_paper.relations,
              out_paper.single_2d_percent, out_paper.single_2d_correct, out_paper.relations);
  s += format("| Graph2Nav (paper) | %.2f %% (%d/%d) | %.2f %% (%d/%d) |\n",
              in_paper.graph2nav_percent, in_paper.graph2nav_correct, in_paper.relations,
              out_paper.graph2nav_percent, out_paper.graph2nav_correct, out_paper.relations);
  const auto pooled = [&](eval::Environment kind, RelationSource source) {
    return poolRelations(reportsOf(r, kind, source));
  };
  const auto in_f = pooled(eval::Environment::kIndoor, RelationSource::kFused);
  const auto out_f = pooled(eval::Environment::kOutdoor, RelationSource::kFused);
  // Both headline rows on the same relations (see PooledRelations); the all-in-view figure below.
  s += format(
      "| **2D graph baseline (ours)** | %s (%zu relations seen together, both objects >= %d px) "
      "| %s (%zu) |\n",
      pct(in_f.baseline_2d_accuracy).c_str(), in_f.coobserved, r.options.eval.appear_min_pixels,
      pct(out_f.baseline_2d_accuracy).c_str(), out_f.coobserved);
  s += format("| **Graph2Nav fused (ours)**, same relations | %s (%zu/%zu) | %s (%zu/%zu) |\n",
              pct(in_f.accuracy_on_coobserved).c_str(), in_f.correct_on_coobserved, in_f.coobserved,
              pct(out_f.accuracy_on_coobserved).c_str(), out_f.correct_on_coobserved,
              out_f.coobserved);
  for (const auto source : {RelationSource::k2d, RelationSource::k3d}) {
    const auto a = pooled(eval::Environment::kIndoor, source);
    const auto b = pooled(eval::Environment::kOutdoor, source);
    s += format("| `--relations %s` (ours), same relations | %s (%zu/%zu) | %s (%zu/%zu) |\n",
                std::string(toString(source)).c_str(), pct(a.accuracy_on_coobserved).c_str(),
                a.correct_on_coobserved, a.coobserved, pct(b.accuracy_on_coobserved).c_str(),
                b.correct_on_coobserved, b.coobserved);
  }
  s += format(
      "| Graph2Nav fused (ours), every evaluated relation in view, incl. pairs never seen "
      "together | %s (%zu/%zu) | %s (%zu/%zu) |\n",
      pct(in_f.accuracy).c_str(), in_f.correct, in_f.relations, pct(out_f.accuracy).c_str(),
      out_f.correct, out_f.relations);
  s += "\nBoth rows of the paper's Table II are scored on the same annotated relations, so ours "
       "are too: the relations whose two objects appear together in at least one keyframe (the "
       "only ones a single 2D graph can label; docs/RESULTS.md, Protocol). The last row scores "
       "the graph on every true relation whose objects are in view.\n";

  s += "\n## Per environment (fused graph unless noted)\n\n";
  s += "| | rel. accuracy, same relations as the 2D baseline | rel. accuracy, all in view | "
       "rel. precision | rel. recall | 2D baseline | 2d / 3d variants (same relations) | "
       "objects in right region | connection recall |\n|---|---|---|---|---|---|---|---|---|\n";
  for (const auto& e : r.environments) {
    const auto& f = e.fused();
    const auto one = [&](RelationSource source) { return poolRelations({&e.reports.at(source)}); };
    const auto f_pool = one(RelationSource::kFused);
    s += format(
        "| %s | %s (%zu/%zu) | %s (%zu/%zu) | %s | %s | %s | %s / %s | %s | %s (%zu/%zu) |\n",
        e.environment.label.c_str(), pct(f_pool.accuracy_on_coobserved).c_str(),
        f_pool.correct_on_coobserved, f_pool.coobserved, pct(f.relations.accuracy).c_str(),
        f.relations.correct, f.relations.gt_relations, pct(f.relations.precision).c_str(),
        pct(f.relations.recall).c_str(),
        f.single_frame_2d ? pct(f.single_frame_2d->accuracy).c_str() : "-",
        pct(one(RelationSource::k2d).accuracy_on_coobserved).c_str(),
        pct(one(RelationSource::k3d).accuracy_on_coobserved).c_str(),
        pct(f.regions.object_region_accuracy).c_str(), pct(f.regions.connection_recall).c_str(),
        f.regions.connections_found, f.regions.gt_connections);
  }

  s += "\n## Checks (issue 5 targets)\n\n";
  bool all_beat = !r.environments.empty();
  double sum_impr = 0.0;
  std::string misses;
  for (const auto& e : r.environments) {
    const auto& f = e.fused();
    const double base = f.single_image ? f.single_image->centroid_error.mean : 0.0;
    const double impr = improvement(base, f.objects.centroid_error.mean);
    sum_impr += impr;
    if (!(f.single_image && f.objects.centroid_error.mean < base)) {
      all_beat = false;
      misses += " " + e.environment.label;
    }
  }
  const double mean_impr = r.environments.empty() ? 0.0 : sum_impr / double(r.environments.size());
  auto mark = [](bool ok) { return ok ? "yes" : "**no**"; };
  s += format("- Fused graph beats the single-image baseline in every environment: %s%s\n",
              mark(all_beat), misses.empty() ? "" : (" (misses:" + misses + ")").c_str());
  s += format("- Mean improvement over the single-image baseline >= 25 %%: %s (%.1f %%)\n",
              mark(mean_impr >= 0.25), 100.0 * mean_impr);
  const bool has_in = in_f.coobserved > 0, has_out = out_f.coobserved > 0;
  if (has_in) {
    s += format(
        "- Fused relation accuracy >= 85 %% indoors (same relations as the baseline): %s "
        "(%s; every relation in view: %s)\n",
        mark(in_f.accuracy_on_coobserved >= 0.85), pct(in_f.accuracy_on_coobserved).c_str(),
        pct(in_f.accuracy).c_str());
    s += format("- 2D baseline within 55-65 %% indoors: %s (%s)\n",
                mark(in_f.baseline_2d_accuracy >= 0.55 && in_f.baseline_2d_accuracy <= 0.65),
                pct(in_f.baseline_2d_accuracy).c_str());
  }
  if (has_out) {
    s += format(
        "- Fused relation accuracy >= 90 %% outdoors (same relations as the baseline): %s "
        "(%s; every relation in view: %s)\n",
        mark(out_f.accuracy_on_coobserved >= 0.90), pct(out_f.accuracy_on_coobserved).c_str(),
        pct(out_f.accuracy).c_str());
    s += format("- 2D baseline within 55-65 %% outdoors: %s (%s)\n",
                mark(out_f.baseline_2d_accuracy >= 0.55 && out_f.baseline_2d_accuracy <= 0.65),
                pct(out_f.baseline_2d_accuracy).c_str());
  }

  s += "\n## Plots\n\n![object error per class](plots/object_error_per_class.svg)\n\n"
       "![relation accuracy per predicate](plots/relation_accuracy_per_predicate.svg)\n\n";
  s += "Per-run files: `<world>/sequence/` (the simulated g2n-seq/1 sequence with gt/), "
       "`<world>/run-{fused,2d,3d}/` (graph.json, observations.jsonl, eval.json — rerun with "
       "`graph2nav eval --run <world>/run-fused --gt <world>/sequence/gt`).\n";
  return s;
}

nlohmann::json paperTablesJson(const PaperTablesResult& r) {
  json j;
  j["options"] = {{"quick", r.options.quick},
                  {"seed", r.options.seed},
                  {"noise", r.options.noise},
                  {"selection", std::string(eval::toString(r.options.eval.selection))}};
  j["seconds"] = r.seconds;
  j["environments"] = json::array();
  for (const auto& e : r.environments) {
    json reports = json::object();
    for (const auto& [source, rep] : e.reports)
      reports[std::string(toString(source))] = eval::toJson(rep);
    json seconds = json::object();
    for (const auto& [source, t] : e.run_seconds) seconds[std::string(toString(source))] = t;
    j["environments"].push_back({{"label", e.environment.label},
                                 {"world", e.environment.world},
                                 {"kind", std::string(eval::toString(e.kind))},
                                 {"sensor", std::string(toString(e.environment.sensor))},
                                 {"noise", e.noise},
                                 {"voxel_size_m", e.voxel_size_m},
                                 {"paper",
                                  {{"single_image_m", e.environment.paper_single_image_m},
                                   {"graph2nav_m", e.environment.paper_graph2nav_m}}},
                                 {"simulation",
                                  {{"keyframes", e.simulation.keyframes},
                                   {"length_m", e.simulation.length_m},
                                   {"objects", e.simulation.objects},
                                   {"relations", e.simulation.relations},
                                   {"loop_closures", e.simulation.loop_closures},
                                   {"seconds", e.simulation.seconds}}},
                                 {"run_seconds", seconds},
                                 {"reports", reports}});
  }
  json table2 = json::object();
  for (const auto kind : {eval::Environment::kIndoor, eval::Environment::kOutdoor}) {
    json k = json::object();
    for (const auto source : relationVariants()) {
      const auto p = poolRelations(reportsOf(r, kind, source));
      k[std::string(toString(source))] = {{"relations", p.relations},
                                          {"correct", p.correct},
                                          {"accuracy", p.accuracy},
                                          {"baseline_2d_accuracy", p.baseline_2d_accuracy},
                                          {"coobserved", p.coobserved},
                                          {"correct_on_coobserved", p.correct_on_coobserved},
                                          {"accuracy_on_coobserved", p.accuracy_on_coobserved}};
    }
    table2[std::string(eval::toString(kind))] = k;
  }
  j["table2"] = table2;
  return j;
}

}  // namespace g2n::experiments
