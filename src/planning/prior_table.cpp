#include "g2n/planning/prior_table.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "g2n/core/label_space.hpp"

namespace g2n::planning {

namespace detail {
extern const std::string_view kDefaultPriorsYaml;
}

namespace {

[[noreturn]] void fail(const std::string& source, const std::string& field,
                       const std::string& why) {
  throw std::invalid_argument(source + ": " + field + ": " + why);
}

std::string lineOf(const YAML::Node& n) {
  const auto m = n.Mark();
  return m.line >= 0 ? " (line " + std::to_string(m.line + 1) + ")" : "";
}

}  // namespace

const PriorTable& PriorTable::defaults() {
  static const PriorTable table =
      fromYaml(detail::kDefaultPriorsYaml, "config/planning/priors.yaml");
  return table;
}

PriorTable PriorTable::fromYaml(std::string_view yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": invalid YAML at line " +
                                std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  if (!root.IsMap()) fail(source, "(root)", "must be a mapping");
  const auto& labels = LabelSpace::psg();
  PriorTable t;
  if (root["format"] && root["format"].as<std::string>("") != "g2n-priors/1") {
    fail(source, "format", "expected 'g2n-priors/1'");
  }
  if (const auto d = root["default_weight"]) {
    double v = -1;
    try {
      v = d.as<double>();
    } catch (const YAML::Exception&) {
      fail(source, "default_weight" + lineOf(d), "must be a number");
    }
    if (!std::isfinite(v) || v < 0) fail(source, "default_weight" + lineOf(d), "must be >= 0");
    t.default_weight_ = v;
  }
  const auto targets = root["targets"];
  if (!targets || !targets.IsMap() || targets.size() == 0) {
    fail(source, "targets", "must be a non-empty mapping of target class → anchors");
  }
  for (const auto& kv : targets) {
    const auto target = kv.first.as<std::string>();
    const std::string tfield = "targets." + target;
    if (!labels.classId(target))
      fail(source, tfield + lineOf(kv.first), "unknown PSG class '" + target + "'");
    if (!kv.second.IsMap())
      fail(source, tfield + lineOf(kv.second), "must be a mapping of anchor classes");
    std::vector<PriorEntry> entries;
    for (const auto& a : kv.second) {
      PriorEntry e;
      e.anchor_class = a.first.as<std::string>();
      const std::string afield = tfield + "." + e.anchor_class;
      if (!labels.classId(e.anchor_class)) {
        fail(source, afield + lineOf(a.first), "unknown PSG class '" + e.anchor_class + "'");
      }
      try {
        if (a.second.IsScalar()) {
          e.weight = a.second.as<double>();
        } else if (a.second.IsMap()) {
          if (!a.second["weight"]) fail(source, afield + lineOf(a.second), "missing 'weight'");
          e.weight = a.second["weight"].as<double>();
          if (a.second["place"]) e.place = a.second["place"].as<std::string>();
        } else {
          fail(source, afield + lineOf(a.second), "must be a number or {weight, place}");
        }
      } catch (const YAML::Exception&) {
        fail(source, afield + ".weight" + lineOf(a.second), "must be a number");
      }
      if (!std::isfinite(e.weight) || e.weight <= 0) {
        fail(source, afield + ".weight" + lineOf(a.second), "must be > 0");
      }
      if (e.place != "on" && e.place != "beside" && e.place != "in front of") {
        fail(source, afield + ".place" + lineOf(a.second),
             "must be on | beside | in front of, got '" + e.place + "'");
      }
      entries.push_back(std::move(e));
    }
    std::stable_sort(entries.begin(), entries.end(),
                     [](const PriorEntry& x, const PriorEntry& y) { return x.weight > y.weight; });
    t.targets_[labels.className(*labels.classId(target))] = std::move(entries);
  }
  if (const auto context = root["context"]) {
    if (!context.IsMap()) {
      fail(source, "context" + lineOf(context), "must be a mapping of target class → boosts");
    }
    for (const auto& kv : context) {
      const auto target = kv.first.as<std::string>();
      const std::string tfield = "context." + target;
      if (!labels.classId(target))
        fail(source, tfield + lineOf(kv.first), "unknown PSG class '" + target + "'");
      const std::string target_name = labels.className(*labels.classId(target));
      if (!t.hasTarget(target_name))
        fail(source, tfield + lineOf(kv.first), "not a target listed under 'targets'");
      if (!kv.second.IsMap())
        fail(source, tfield + lineOf(kv.second), "must be a mapping of small class → boost");
      auto& boosts = t.context_[target_name];
      for (const auto& c : kv.second) {
        const auto cls = c.first.as<std::string>();
        const std::string cfield = tfield + "." + cls;
        if (!labels.classId(cls))
          fail(source, cfield + lineOf(c.first), "unknown PSG class '" + cls + "'");
        double v = -1;
        try {
          v = c.second.as<double>();
        } catch (const YAML::Exception&) {
          fail(source, cfield + lineOf(c.second), "must be a number");
        }
        if (!std::isfinite(v) || v <= 0) fail(source, cfield + lineOf(c.second), "must be > 0");
        boosts[labels.className(*labels.classId(cls))] = v;
      }
    }
  }
  return t;
}

PriorTable PriorTable::load(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open prior table");
  std::stringstream ss;
  ss << in.rdbuf();
  return fromYaml(ss.str(), path.string());
}

double PriorTable::weight(std::string_view target_class, std::string_view anchor_class) const {
  const auto it = targets_.find(target_class);
  if (it == targets_.end()) return 0.0;
  for (const auto& e : it->second) {
    if (e.anchor_class == anchor_class) return e.weight;
  }
  return default_weight_;
}

bool PriorTable::hasTarget(std::string_view target_class) const {
  return targets_.find(target_class) != targets_.end();
}

const std::vector<PriorEntry>& PriorTable::entries(std::string_view target_class) const {
  static const std::vector<PriorEntry> kNone;
  const auto it = targets_.find(target_class);
  return it == targets_.end() ? kNone : it->second;
}

double PriorTable::contextBoost(std::string_view target_class, std::string_view small_class) const {
  const auto& boosts = context(target_class);
  const auto it = boosts.find(small_class);
  return it == boosts.end() ? 0.0 : it->second;
}

double PriorTable::contextFactor(std::string_view target_class,
                                 const std::vector<std::string>& small_classes) const {
  double f = 1.0;
  for (std::size_t i = 0; i < small_classes.size(); ++i) {
    // Each class counts once: three books on a table say no more than one.
    if (std::find(small_classes.begin(), small_classes.begin() + static_cast<std::ptrdiff_t>(i),
                  small_classes[i]) != small_classes.begin() + static_cast<std::ptrdiff_t>(i))
      continue;
    f += contextBoost(target_class, small_classes[i]);
  }
  return f;
}

const std::map<std::string, double, std::less<>>& PriorTable::context(
    std::string_view target_class) const {
  static const std::map<std::string, double, std::less<>> kNone;
  const auto it = context_.find(target_class);
  return it == context_.end() ? kNone : it->second;
}

std::vector<std::string> PriorTable::targets() const {
  std::vector<std::string> out;
  for (const auto& [k, v] : targets_) out.push_back(k);
  return out;
}

}  // namespace g2n::planning
