#pragma once
// Typical object sizes per class: the priors of the amodal centroid estimate (amodal_centroid.hpp).
// They are facts about the world, kept as data in config/graph/class_sizes.yaml (each entry names
// its source) and compiled in as the default table, so the graph module needs no file I/O.
//
//   format: g2n-class-sizes/1
//   classes:
//     car: {length_m: 3.88, width_m: 1.63, height_m: 1.53, source: "..."}
//
// Classes are looked up by PSG class name; a class that is not listed has no prior.

#include <map>
#include <optional>
#include <string>
#include <string_view>

namespace g2n {

class LabelSpace;

struct ClassSizePrior {
  double length_m = 0.0;  // horizontal footprint, long axis
  double width_m = 0.0;   // horizontal footprint, short axis (<= length_m)
  double height_m = 0.0;
  std::string source;  // where the figures come from

  // Throws std::invalid_argument naming the field: sizes must be finite and positive, width_m <=
  // length_m. `where` prefixes the message (e.g. "class_sizes.yaml: classes.car").
  void validate(const std::string& where) const;
};

class ClassSizeTable {
 public:
  ClassSizeTable() = default;

  // The compiled-in config/graph/class_sizes.yaml.
  static const ClassSizeTable& defaults();
  // Parses the YAML text above. Throws std::invalid_argument "<source>:<line>: <field>: <problem>"
  // on malformed YAML, a wrong format tag, unknown keys, missing or invalid sizes.
  static ClassSizeTable fromYaml(std::string_view yaml_text, const std::string& source);

  // Adds or replaces one class (validated).
  void set(const std::string& class_name, ClassSizePrior prior);
  std::optional<ClassSizePrior> find(std::string_view class_name) const;
  const std::map<std::string, ClassSizePrior, std::less<>>& entries() const { return entries_; }
  bool empty() const { return entries_.empty(); }

  // Throws std::invalid_argument naming the first class the label space does not know.
  void requireKnownClasses(const LabelSpace& labels, const std::string& where) const;

 private:
  std::map<std::string, ClassSizePrior, std::less<>> entries_;
};

}  // namespace g2n
