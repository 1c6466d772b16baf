#include "g2n/experiments/search_bench.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <numeric>
#include <random>
#include <stdexcept>
#include <thread>

#include "g2n/io/svg.hpp"

namespace g2n::experiments {

void SearchBenchOptions::validate() const {
  if (episodes == 0) throw std::invalid_argument("SearchBenchOptions.episodes: must be >= 1");
  if (threads < 0) throw std::invalid_argument("SearchBenchOptions.threads: must be >= 0");
  if (bootstrap_samples < 100) {
    throw std::invalid_argument("SearchBenchOptions.bootstrap_samples: must be >= 100");
  }
  episode.validate();
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

SearchModeSummary summarizeMode(const std::vector<const SearchEpisodeResult*>& rs) {
  SearchModeSummary m;
  if (rs.empty()) return m;
  std::vector<double> times;
  double sighting_sum = 0.0;
  for (const auto* r : rs) {
    m.success_rate += r->success ? 1.0 : 0.0;
    times.push_back(r->time_s);
    m.mean_time_s += r->time_s;
    m.mean_path_m += r->path_length_m;
    m.mean_keyframes += static_cast<double>(r->keyframes);
    m.mean_plans += static_cast<double>(r->plans);
    m.mean_llm_latency_s += r->llm_latency_s;
    if (r->first_sighting_s >= 0) {
      sighting_sum += r->first_sighting_s;
      ++m.sightings;
    }
    m.context.plans += r->context.plans;
    m.context.anchor_mapped += r->context.anchor_mapped;
    m.context.context_nearby += r->context.context_nearby;
    m.context.context_related += r->context.context_related;
    m.context.anchor_first += r->context.anchor_first;
    m.context_objects += r->context_objects;
    m.context_objects_true += r->context_objects_true;
  }
  m.mean_first_sighting_s = m.sightings ? sighting_sum / static_cast<double>(m.sightings) : -1.0;
  m.n = rs.size();
  const double n = static_cast<double>(rs.size());
  m.success_rate /= n;
  m.mean_time_s /= n;
  m.mean_path_m /= n;
  m.mean_keyframes /= n;
  m.mean_plans /= n;
  m.mean_llm_latency_s /= n;
  m.median_time_s = median(times);
  return m;
}

}  // namespace

void summarize(SearchBenchReport& report, std::size_t bootstrap_samples, std::uint64_t seed) {
  std::vector<const SearchEpisodeResult*> without, with;
  std::vector<double> per_episode;
  for (auto& row : report.rows) {
    without.push_back(&row.without_relations);
    with.push_back(&row.with_relations);
    row.reduction = row.without_relations.time_s > 0
                        ? 1.0 - row.with_relations.time_s / row.without_relations.time_s
                        : 0.0;
    per_episode.push_back(row.reduction);
  }
  report.without_relations = summarizeMode(without);
  report.with_relations = summarizeMode(with);
  report.reduction =
      report.without_relations.mean_time_s > 0
          ? 1.0 - report.with_relations.mean_time_s / report.without_relations.mean_time_s
          : 0.0;
  report.median_episode_reduction = median(per_episode);
  // Percentile bootstrap over episodes (pairs resampled together), seeded.
  const std::size_t n = report.rows.size();
  if (n == 0) return;
  std::mt19937_64 rng(seed ^ 0xB0075742ull);
  std::uniform_int_distribution<std::size_t> pick(0, n - 1);
  std::vector<double> stats;
  stats.reserve(bootstrap_samples);
  for (std::size_t b = 0; b < bootstrap_samples; ++b) {
    double sw = 0, swo = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const auto& row = report.rows[pick(rng)];
      sw += row.with_relations.time_s;
      swo += row.without_relations.time_s;
    }
    stats.push_back(swo > 0 ? 1.0 - sw / swo : 0.0);
  }
  std::sort(stats.begin(), stats.end());
  auto q = [&](double p) {
    const double pos = p * static_cast<double>(stats.size() - 1);
    const auto lo = static_cast<std::size_t>(std::floor(pos));
    const auto hi = std::min(lo + 1, stats.size() - 1);
    return stats[lo] + (pos - static_cast<double>(lo)) * (stats[hi] - stats[lo]);
  };
  report.reduction_ci_low = q(0.025);
  report.reduction_ci_high = q(0.975);
}

SearchBenchReport runSearchBench(const SearchBenchOptions& options,
                                 const std::function<void(std::size_t, std::size_t)>& progress) {
  options.validate();
  const auto t0 = std::chrono::steady_clock::now();
  SearchBenchReport report;
  report.world = options.world;
  report.seed = options.seed;
  report.rows.resize(options.episodes);
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  const std::size_t threads = std::min<std::size_t>(
      options.episodes, options.threads > 0 ? static_cast<std::size_t>(options.threads) : hw);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mutex;
  std::exception_ptr error;
  auto worker = [&] {
    for (std::size_t i; (i = next++) < options.episodes;) {
      try {
        ScenarioOptions so;
        so.world = options.world;
        so.seed = options.seed + i;
        so.target_class = options.target_class;
        const SearchScenario sc = makeSearchScenario(so);
        SearchBenchRow row;
        row.episode = i + 1;
        row.seed = so.seed;
        row.target_class = sc.target_class;
        row.anchor_class = sc.anchor_class;
        row.placement = sc.placement;
        row.anchor_prior_p = sc.anchor_prior_p;
        row.anchor_context_p = sc.anchor_context_p;
        SearchEpisodeConfig c = options.episode;
        c.use_relations = false;
        row.without_relations = runSearchEpisode(sc, c);
        c.use_relations = true;
        row.with_relations = runSearchEpisode(sc, c);
        report.rows[i] = std::move(row);
      } catch (...) {
        std::lock_guard lock(mutex);
        if (!error) error = std::current_exception();
        next = options.episodes;
      }
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard lock(mutex);
        progress(d, options.episodes);
      }
    }
  };
  std::vector<std::thread> pool;
  for (std::size_t t = 0; t < threads; ++t) pool.emplace_back(worker);
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  summarize(report, options.bootstrap_samples, options.seed);
  report.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return report;
}

std::string formatSearchTable(const SearchBenchReport& r, std::size_t max_rows) {
  std::string out;
  char line[256];
  out += "| episode | target | placed | no relations (s) | with relations (s) | improvement |\n";
  out += "|---:|---|---|---:|---:|---:|\n";
  std::size_t shown = 0;
  for (const auto& row : r.rows) {
    if (max_rows && shown++ >= max_rows) break;
    std::snprintf(line, sizeof line, "| %zu | %s | %s %s | %.1f%s | %.1f%s | %.2f %% |\n",
                  row.episode, row.target_class.c_str(), row.placement.c_str(),
                  row.anchor_class.c_str(), row.without_relations.time_s,
                  row.without_relations.success ? "" : " (not found)", row.with_relations.time_s,
                  row.with_relations.success ? "" : " (not found)", 100.0 * row.reduction);
    out += line;
  }
  if (max_rows && r.rows.size() > max_rows) {
    out += "| … | " + std::to_string(r.rows.size() - max_rows) + " more episodes | | | | |\n";
  }
  std::snprintf(line, sizeof line, "| **mean** | | | **%.1f** | **%.1f** | **%.2f %%** |\n",
                r.without_relations.mean_time_s, r.with_relations.mean_time_s, 100.0 * r.reduction);
  out += line;
  std::snprintf(line, sizeof line, "| median | | | %.1f | %.1f | %.2f %% (per episode) |\n",
                r.without_relations.median_time_s, r.with_relations.median_time_s,
                100.0 * r.median_episode_reduction);
  out += line;
  std::snprintf(line, sizeof line, "| success | | | %.1f %% | %.1f %% | |\n",
                100.0 * r.without_relations.success_rate, 100.0 * r.with_relations.success_rate);
  out += line;
  std::snprintf(
      line, sizeof line,
      "\nReduction of the mean search time: %.1f %% (95 %% bootstrap interval %.1f … %.1f %%) "
      "over %zu episodes in '%s', seed %llu.\n",
      100.0 * r.reduction, 100.0 * r.reduction_ci_low, 100.0 * r.reduction_ci_high, r.rows.size(),
      r.world.c_str(), static_cast<unsigned long long>(r.seed));
  out += line;
  return out;
}

nlohmann::json toJson(const SearchEpisodeResult& r) {
  nlohmann::json j = {{"success", r.success},
                      {"time_s", r.time_s},
                      {"motion_s", r.motion_s},
                      {"look_s", r.look_s},
                      {"planning_s", r.planning_s},
                      {"llm_latency_s", r.llm_latency_s},
                      {"planner_cpu_s", r.planner_cpu_s},
                      {"path_length_m", r.path_length_m},
                      {"keyframes", r.keyframes},
                      {"plans", r.plans},
                      {"stops", r.stops},
                      {"explorations", r.explorations},
                      {"llm_fallbacks", r.llm_fallbacks},
                      {"large_objects_in_graph", r.large_objects_in_graph},
                      {"relations_in_graph", r.relations_in_graph},
                      {"found_by", r.found_by},
                      {"first_sighting_s", r.first_sighting_s},
                      {"context",
                       {{"plans", r.context.plans},
                        {"anchor_mapped", r.context.anchor_mapped},
                        {"context_nearby", r.context.context_nearby},
                        {"context_related", r.context.context_related},
                        {"anchor_first", r.context.anchor_first}}},
                      {"context_objects", r.context_objects},
                      {"context_objects_true", r.context_objects_true},
                      {"sim_wall_s", r.sim_wall_s},
                      {"pipeline_wall_s", r.pipeline_wall_s}};
  return j;
}

namespace {
nlohmann::json modeJson(const SearchModeSummary& m) {
  auto share = [&](std::size_t n) {
    return m.context.plans ? static_cast<double>(n) / static_cast<double>(m.context.plans) : 0.0;
  };
  return {
      {"success_rate", m.success_rate},
      {"mean_time_s", m.mean_time_s},
      {"median_time_s", m.median_time_s},
      {"mean_path_m", m.mean_path_m},
      {"mean_keyframes", m.mean_keyframes},
      {"mean_plans", m.mean_plans},
      {"mean_llm_latency_s", m.mean_llm_latency_s},
      {"sightings", m.sightings},
      {"mean_first_sighting_s", m.mean_first_sighting_s},
      {"context",
       {{"plans", m.context.plans},
        {"anchor_mapped", share(m.context.anchor_mapped)},
        {"context_nearby", share(m.context.context_nearby)},
        {"context_related", share(m.context.context_related)},
        {"anchor_first", share(m.context.anchor_first)}}},
      {"context_objects_per_episode",
       static_cast<double>(m.context_objects) / static_cast<double>(std::max<std::size_t>(1, m.n))},
      {"context_object_precision", m.context_objects ? static_cast<double>(m.context_objects_true) /
                                                           static_cast<double>(m.context_objects)
                                                     : 0.0}};
}
}  // namespace

nlohmann::json toJson(const SearchBenchReport& r) {
  nlohmann::json rows = nlohmann::json::array();
  for (const auto& row : r.rows) {
    rows.push_back({{"episode", row.episode},
                    {"seed", row.seed},
                    {"target", row.target_class},
                    {"anchor", row.anchor_class},
                    {"placement", row.placement},
                    {"anchor_prior_p", row.anchor_prior_p},
                    {"anchor_context_p", row.anchor_context_p},
                    {"without_relations", toJson(row.without_relations)},
                    {"with_relations", toJson(row.with_relations)},
                    {"reduction", row.reduction}});
  }
  // What the scenario's relational placement says (SearchScenario::anchor_context_p): the mean
  // chance of the true anchor with and without its context.
  double prior_p = 0.0, context_p = 0.0;
  for (const auto& row : r.rows) prior_p += row.anchor_prior_p, context_p += row.anchor_context_p;
  const double n = static_cast<double>(std::max<std::size_t>(1, r.rows.size()));
  return {{"world", r.world},
          {"seed", r.seed},
          {"scenario",
           {{"mean_anchor_prior_p", prior_p / n}, {"mean_anchor_context_p", context_p / n}}},
          {"episodes", r.rows.size()},
          {"without_relations", modeJson(r.without_relations)},
          {"with_relations", modeJson(r.with_relations)},
          {"reduction", r.reduction},
          {"reduction_ci95", {r.reduction_ci_low, r.reduction_ci_high}},
          {"median_episode_reduction", r.median_episode_reduction},
          {"wall_s", r.wall_s},
          {"rows", rows}};
}

void writeSearchPathsSvg(const SearchScenario& s, const SearchEpisodeResult* without,
                         const SearchEpisodeResult* with, const std::filesystem::path& path) {
  const auto& grid = *s.occupancy;
  const double w_m = grid.width() * grid.resolution(), h_m = grid.height() * grid.resolution();
  const double px = 700.0, margin = 20.0, legend = 60.0;
  const double scale = px / std::max(w_m, h_m);
  io::SvgDocument doc(w_m * scale + 2 * margin, h_m * scale + 2 * margin + legend);
  doc.setBackground("white");
  doc.setTitle("object search: " + s.world_name + " seed " + std::to_string(s.seed));
  const io::SvgDocument::Frame f(grid.origin().x(), grid.origin().y(), grid.origin().x() + w_m,
                                 grid.origin().y() + h_m, margin, margin, w_m * scale, h_m * scale,
                                 true);
  const double cell = grid.resolution() * f.scaleX();
  for (int y = 0; y < grid.height(); ++y) {
    for (int x = 0; x < grid.width(); ++x) {
      if (!grid.obstacle({x, y})) continue;
      const Vec2 c = grid.centerOf({x, y});
      doc.rect(f.x(c.x()) - cell / 2, f.y(c.y()) - cell / 2, cell, cell,
               io::SvgStyle::filled("#bbbbbb"));
    }
  }
  for (const auto& o : s.world->objects) {
    if (!o.gt.is_large || o.is_ground || o.is_overhead) continue;
    const Vec3& c = o.gt.centroid;
    doc.text(f.x(c.x()), f.y(c.y()), o.gt.class_name,
             io::SvgTextStyle::sized(9, io::SvgAnchor::kMiddle, "#555555"));
  }
  const Vec3 t = s.world->find(s.target_instance)->gt.centroid;
  doc.circle(f.x(t.x()), f.y(t.y()), 6, [] {
    auto st = io::SvgStyle::filled("#2ca02c");
    st.stroke = "black";
    st.stroke_width = 1;
    return st;
  }());
  doc.circle(f.x(s.start_xy.x()), f.y(s.start_xy.y()), 5, io::SvgStyle::filled("black"));
  auto draw = [&](const SearchEpisodeResult* r, const char* colour, const std::string& label,
                  double ly) {
    if (!r) return;
    std::vector<std::pair<double, double>> pts;
    for (const auto& p : r->trajectory) pts.push_back(f(p.xy.x(), p.xy.y()));
    doc.polyline(pts, io::SvgStyle::stroked(colour, 2.5, 0.85));
    for (const auto& p : r->trajectory) {
      if (p.event == "stop")
        doc.circle(f.x(p.xy.x()), f.y(p.xy.y()), 3.5, io::SvgStyle::filled(colour));
    }
    const double y0 = h_m * scale + 2 * margin + ly;
    doc.line(margin, y0, margin + 30, y0, io::SvgStyle::stroked(colour, 3));
    char b[160];
    std::snprintf(b, sizeof b, "%s: %.1f s, %.1f m%s", label.c_str(), r->time_s, r->path_length_m,
                  r->success ? "" : " (not found)");
    doc.text(margin + 38, y0 + 4, b, io::SvgTextStyle::sized(13));
  };
  draw(without, "#ff7f0e", "no relations (SayNav)", 10);
  draw(with, "#1f77b4", "with relations (Graph2Nav)", 32);
  doc.text(w_m * scale + margin, h_m * scale + 2 * margin + 10,
           "target: " + s.target_class + " (green), start: black",
           io::SvgTextStyle::sized(11, io::SvgAnchor::kEnd));
  doc.save(path);
}

}  // namespace g2n::experiments
