#include "g2n/graph/class_sizes.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <stdexcept>

#include "g2n/core/label_space.hpp"

namespace g2n {

namespace detail {
extern const std::string_view kDefaultClassSizesYaml;
}

void ClassSizePrior::validate(const std::string& where) const {
  auto positive = [&](double v, const char* field) {
    if (!(std::isfinite(v) && v > 0.0)) {
      throw std::invalid_argument(where + "." + field +
                                  ": must be a positive size in metres, got " + std::to_string(v));
    }
  };
  positive(length_m, "length_m");
  positive(width_m, "width_m");
  positive(height_m, "height_m");
  if (width_m > length_m) {
    throw std::invalid_argument(where + ".width_m: must not exceed length_m (" +
                                std::to_string(width_m) + " > " + std::to_string(length_m) + ")");
  }
}

namespace {

[[noreturn]] void fail(const std::string& source, const YAML::Node& n, const std::string& field,
                       const std::string& what) {
  std::string msg = source;
  if (n.Mark().line >= 0) {
    msg += ':';
    msg += std::to_string(n.Mark().line + 1);
  }
  throw std::invalid_argument(msg + ": " + field + ": " + what);
}

double sizeField(const std::string& source, const YAML::Node& entry, const std::string& path,
                 const char* key) {
  const YAML::Node v = entry[key];
  if (!v) fail(source, entry, path + "." + key, "missing");
  if (!v.IsScalar()) fail(source, v, path + "." + key, "expected a number");
  try {
    return v.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, v, path + "." + key, "expected a number, got '" + v.Scalar() + "'");
  }
}

}  // namespace

const ClassSizeTable& ClassSizeTable::defaults() {
  static const ClassSizeTable table =
      fromYaml(detail::kDefaultClassSizesYaml, "config/graph/class_sizes.yaml");
  return table;
}

ClassSizeTable ClassSizeTable::fromYaml(std::string_view yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(std::string(yaml_text));
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ":" + std::to_string(e.mark.line + 1) +
                                ": not valid YAML (" + e.msg + ")");
  }
  if (!root.IsMap()) throw std::invalid_argument(source + ": expected a mapping at the top level");
  for (const auto& kv : root) {
    const auto key = kv.first.as<std::string>();
    if (key != "format" && key != "classes") {
      fail(source, kv.first, key, "unknown key (known: classes, format)");
    }
  }
  const YAML::Node format = root["format"];
  if (!format || !format.IsScalar() || format.Scalar() != "g2n-class-sizes/1") {
    fail(source, format ? format : root, "format", "expected g2n-class-sizes/1");
  }
  const YAML::Node classes = root["classes"];
  if (!classes || !classes.IsMap()) {
    fail(source, classes ? classes : root, "classes", "expected a mapping of class names");
  }
  ClassSizeTable table;
  for (const auto& kv : classes) {
    const auto name = kv.first.as<std::string>();
    const std::string path = "classes." + name;
    const YAML::Node& entry = kv.second;
    if (!entry.IsMap()) fail(source, entry, path, "expected length_m, width_m, height_m, source");
    for (const auto& f : entry) {
      const auto k = f.first.as<std::string>();
      if (k != "length_m" && k != "width_m" && k != "height_m" && k != "source") {
        fail(source, f.first, path + "." + k,
             "unknown key (known: height_m, length_m, source, width_m)");
      }
    }
    ClassSizePrior p;
    p.length_m = sizeField(source, entry, path, "length_m");
    p.width_m = sizeField(source, entry, path, "width_m");
    p.height_m = sizeField(source, entry, path, "height_m");
    const YAML::Node src = entry["source"];
    if (!src || !src.IsScalar() || src.Scalar().empty()) {
      fail(source, src ? src : entry, path + ".source", "missing: name where the sizes come from");
    }
    p.source = src.Scalar();
    try {
      p.validate(path);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ":" + std::to_string(entry.Mark().line + 1) + ": " +
                                  e.what());
    }
    table.entries_[name] = std::move(p);
  }
  return table;
}

void ClassSizeTable::set(const std::string& class_name, ClassSizePrior prior) {
  prior.validate("ClassSizeTable." + class_name);
  entries_[class_name] = std::move(prior);
}

std::optional<ClassSizePrior> ClassSizeTable::find(std::string_view class_name) const {
  const auto it = entries_.find(class_name);
  if (it == entries_.end()) return std::nullopt;
  return it->second;
}

void ClassSizeTable::requireKnownClasses(const LabelSpace& labels, const std::string& where) const {
  for (const auto& [name, prior] : entries_) {
    if (!labels.classId(name)) {
      throw std::invalid_argument(where + ": class '" + name + "' is not in the label space");
    }
  }
}

}  // namespace g2n
