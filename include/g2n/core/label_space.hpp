#pragma once
// The label space: object classes (things first, then stuff) and predicates. Loaded from the PSG
// lists by default (config/labels/, compiled in); nothing else in graph2nav hard-codes counts.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

namespace g2n {

using ClassId = std::int32_t;      // 0-based index into the class list
using PredicateId = std::int32_t;  // 0-based index into the predicate list
inline constexpr ClassId kNoClass = -1;

class LabelSpace {
 public:
  // The PSG label space (133 classes: 80 things then 53 stuff; 56 predicates) with the default
  // large-object classes.
  static const LabelSpace& psg();

  // Classes [0, num_thing_classes) are things, the rest stuff. Throws on empty or duplicate names.
  LabelSpace(std::vector<std::string> classes, std::size_t num_thing_classes,
             std::vector<std::string> predicates);
  // Same, from newline-separated lists (blank lines ignored).
  static LabelSpace fromText(std::string_view classes_text, std::size_t num_thing_classes,
                             std::string_view predicates_text);

  std::size_t numClasses() const { return classes_.size(); }
  std::size_t numThingClasses() const { return num_things_; }
  std::size_t numPredicates() const { return predicates_.size(); }

  bool validClass(ClassId c) const { return c >= 0 && static_cast<std::size_t>(c) < classes_.size(); }
  bool validPredicate(PredicateId p) const {
    return p >= 0 && static_cast<std::size_t>(p) < predicates_.size();
  }
  // Throws std::out_of_range naming the id when invalid.
  const std::string& className(ClassId c) const;
  const std::string& predicateName(PredicateId p) const;
  // Name without the PSG suffixes ("-merged", "-other", "-stuff"), spaces as '_': "dining_table",
  // "tree", "wall". Used for object names in prompts and exports.
  std::string shortName(ClassId c) const;

  std::optional<ClassId> classId(std::string_view name) const;  // exact or short name
  std::optional<PredicateId> predicateId(std::string_view name) const;
  ClassId requireClass(std::string_view name) const;  // throws std::invalid_argument
  PredicateId requirePredicate(std::string_view name) const;

  bool isThing(ClassId c) const { return validClass(c) && static_cast<std::size_t>(c) < num_things_; }
  bool isStuff(ClassId c) const { return validClass(c) && !isThing(c); }

  // Large objects (furniture-sized; SayNav's layer of landmarks). Configurable by name.
  bool isLarge(ClassId c) const { return validClass(c) && large_[static_cast<std::size_t>(c)]; }
  void setLargeClasses(const std::vector<std::string>& names);  // throws on unknown name
  std::vector<std::string> largeClassNames() const;
  static const std::vector<std::string>& defaultLargeClassNames();

  const std::vector<std::string>& classNames() const { return classes_; }
  const std::vector<std::string>& predicateNames() const { return predicates_; }

 private:
  std::vector<std::string> classes_;
  std::size_t num_things_;
  std::vector<std::string> predicates_;
  std::vector<bool> large_;
  std::unordered_map<std::string, ClassId> class_index_;
  std::unordered_map<std::string, PredicateId> predicate_index_;
};

}  // namespace g2n
