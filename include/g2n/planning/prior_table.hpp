#pragma once
// The commonsense prior of object search: how likely a target class is found near a large object
// of each class (config/planning/priors.yaml documents the table and its format).

#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace g2n::planning {

struct PriorEntry {
  std::string anchor_class;  // PSG class name of the large object
  double weight = 0.0;       // relative, > 0
  std::string place = "on";  // how a scenario puts the target there: on | beside | in front of
};

class PriorTable {
 public:
  // The table compiled in from config/planning/priors.yaml.
  static const PriorTable& defaults();
  // Parses the YAML text; errors name `source` and the field ("priors.yaml: targets.bottle.chair.
  // weight: must be > 0"). Throws std::invalid_argument.
  static PriorTable fromYaml(std::string_view yaml_text, const std::string& source);
  static PriorTable load(const std::filesystem::path& path);  // + runtime_error when unreadable

  // Weight of finding `target_class` near an object of `anchor_class` (default_weight when the
  // pair is not listed; 0 for an unknown target).
  double weight(std::string_view target_class, std::string_view anchor_class) const;
  bool hasTarget(std::string_view target_class) const;
  // Entries of one target, sorted by weight (highest first); empty for an unknown target.
  const std::vector<PriorEntry>& entries(std::string_view target_class) const;
  std::vector<std::string> targets() const;
  double defaultWeight() const { return default_weight_; }

  // Relational context (the `context:` section): small objects that co-occur with the target
  // raise the chance that it is at the large object they are on / beside. contextBoost is the
  // boost of one small class (0 when not listed); contextFactor = 1 + the boosts of the distinct
  // listed classes among `small_classes` (the factor an anchor's weight is multiplied by).
  double contextBoost(std::string_view target_class, std::string_view small_class) const;
  double contextFactor(std::string_view target_class,
                       const std::vector<std::string>& small_classes) const;
  // Context classes of one target with their boosts (empty for a target without context).
  const std::map<std::string, double, std::less<>>& context(std::string_view target_class) const;

 private:
  double default_weight_ = 0.02;
  std::map<std::string, std::vector<PriorEntry>, std::less<>> targets_;
  std::map<std::string, std::map<std::string, double, std::less<>>, std::less<>> context_;
};

}  // namespace g2n::planning
