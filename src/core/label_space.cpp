#include "g2n/core/label_space.hpp"

#include <stdexcept>

namespace g2n {

namespace detail {
extern const std::string_view kPsgClassesText;
extern const unsigned kPsgNumThingClasses;
extern const std::string_view kPsgPredicatesText;
}  // namespace detail

namespace {

std::vector<std::string> splitLines(std::string_view text) {
  std::vector<std::string> out;
  std::size_t start = 0;
  while (start <= text.size()) {
    std::size_t end = text.find('\n', start);
    if (end == std::string_view::npos) end = text.size();
    std::string line(text.substr(start, end - start));
    while (!line.empty() && (line.back() == '\r' || line.back() == ' ' || line.back() == '\t')) {
      line.pop_back();
    }
    if (!line.empty()) out.push_back(std::move(line));
    start = end + 1;
  }
  return out;
}

std::string stripSuffix(std::string s, std::string_view suffix) {
  if (s.size() > suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0) {
    s.resize(s.size() - suffix.size());
  }
  return s;
}

std::string makeShortName(const std::string& name) {
  std::string s = stripSuffix(name, "-merged");
  s = stripSuffix(s, "-other");
  s = stripSuffix(s, "-stuff");
  for (char& ch : s) {
    if (ch == ' ' || ch == '-') ch = '_';
  }
  return s;
}

}  // namespace

LabelSpace::LabelSpace(std::vector<std::string> classes, std::size_t num_thing_classes,
                       std::vector<std::string> predicates)
    : classes_(std::move(classes)),
      num_things_(num_thing_classes),
      predicates_(std::move(predicates)),
      large_(classes_.size(), false) {
  if (classes_.empty()) throw std::invalid_argument("LabelSpace: class list is empty");
  if (num_things_ > classes_.size()) {
    throw std::invalid_argument("LabelSpace: num_thing_classes " + std::to_string(num_things_) +
                                " exceeds the number of classes " +
                                std::to_string(classes_.size()));
  }
  for (std::size_t i = 0; i < classes_.size(); ++i) {
    if (classes_[i].empty()) throw std::invalid_argument("LabelSpace: empty class name");
    if (!class_index_.emplace(classes_[i], static_cast<ClassId>(i)).second) {
      throw std::invalid_argument("LabelSpace: duplicate class name '" + classes_[i] + "'");
    }
  }
  // Short names resolve too, unless two classes share one.
  std::unordered_map<std::string, int> short_count;
  for (const auto& c : classes_) ++short_count[makeShortName(c)];
  for (std::size_t i = 0; i < classes_.size(); ++i) {
    const std::string s = makeShortName(classes_[i]);
    if (short_count[s] == 1) class_index_.emplace(s, static_cast<ClassId>(i));
  }
  for (std::size_t i = 0; i < predicates_.size(); ++i) {
    if (!predicate_index_.emplace(predicates_[i], static_cast<PredicateId>(i)).second) {
      throw std::invalid_argument("LabelSpace: duplicate predicate '" + predicates_[i] + "'");
    }
  }
  std::vector<std::string> known_large;
  for (const auto& name : defaultLargeClassNames()) {
    if (class_index_.count(name)) known_large.push_back(name);
  }
  setLargeClasses(known_large);
}

LabelSpace LabelSpace::fromText(std::string_view classes_text, std::size_t num_thing_classes,
                                std::string_view predicates_text) {
  return LabelSpace(splitLines(classes_text), num_thing_classes, splitLines(predicates_text));
}

const LabelSpace& LabelSpace::psg() {
  static const LabelSpace space = fromText(detail::kPsgClassesText, detail::kPsgNumThingClasses,
                                           detail::kPsgPredicatesText);
  return space;
}

const std::string& LabelSpace::className(ClassId c) const {
  if (!validClass(c)) throw std::out_of_range("LabelSpace: unknown class id " + std::to_string(c));
  return classes_[static_cast<std::size_t>(c)];
}

const std::string& LabelSpace::predicateName(PredicateId p) const {
  if (!validPredicate(p)) {
    throw std::out_of_range("LabelSpace: unknown predicate id " + std::to_string(p));
  }
  return predicates_[static_cast<std::size_t>(p)];
}

std::string LabelSpace::shortName(ClassId c) const { return makeShortName(className(c)); }

std::optional<ClassId> LabelSpace::classId(std::string_view name) const {
  const auto it = class_index_.find(std::string(name));
  if (it == class_index_.end()) return std::nullopt;
  return it->second;
}

std::optional<PredicateId> LabelSpace::predicateId(std::string_view name) const {
  const auto it = predicate_index_.find(std::string(name));
  if (it == predicate_index_.end()) return std::nullopt;
  return it->second;
}

ClassId LabelSpace::requireClass(std::string_view name) const {
  if (auto c = classId(name)) return *c;
  throw std::invalid_argument("unknown class '" + std::string(name) + "'");
}

PredicateId LabelSpace::requirePredicate(std::string_view name) const {
  if (auto p = predicateId(name)) return *p;
  throw std::invalid_argument("unknown predicate '" + std::string(name) + "'");
}

void LabelSpace::setLargeClasses(const std::vector<std::string>& names) {
  std::vector<bool> large(classes_.size(), false);
  for (const auto& n : names) large[static_cast<std::size_t>(requireClass(n))] = true;
  large_ = std::move(large);
}

std::vector<std::string> LabelSpace::largeClassNames() const {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < classes_.size(); ++i) {
    if (large_[i]) out.push_back(classes_[i]);
  }
  return out;
}

const std::vector<std::string>& LabelSpace::defaultLargeClassNames() {
  // Furniture, appliances and outdoor landmarks a robot navigates by (SayNav's large objects).
  static const std::vector<std::string> names = {
      "bench",          "chair",       "couch",          "potted plant",  "bed",
      "dining table",   "toilet",      "tv",             "microwave",     "oven",
      "sink",           "refrigerator", "car",           "truck",         "bus",
      "motorcycle",     "bicycle",     "counter",        "shelf",         "cabinet-merged",
      "table-merged",   "door-stuff",  "tree-merged",    "house",         "building-other-merged",
      "fence-merged",   "tent"};
  return names;
}

}  // namespace g2n
