#include "g2n/sim/world_spec.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <sstream>
#include <stdexcept>

#include "g2n/core/label_space.hpp"
#include "g2n/io/atomic_file.hpp"

namespace g2n::sim {

namespace {

const std::set<std::string>& placements() {
  static const std::set<std::string> p = {"wall", "wall_mounted", "center",   "grid",
                                          "rows", "scatter",      "perimeter"};
  return p;
}

const std::set<std::string>& childRelations() {
  static const std::set<std::string> r = {"on",          "in",         "beside",
                                          "in front of", "leaning on", "over"};
  return r;
}

std::string joinSet(const std::set<std::string>& s) {
  std::string out;
  for (const auto& x : s) out += (out.empty() ? "" : ", ") + x;
  return out;
}

void requireClass(const std::string& field, const std::string& name) {
  if (!LabelSpace::psg().classId(name)) {
    throw std::invalid_argument(field + ": unknown class '" + name + "'");
  }
}

void requireSize(const std::string& field, const std::optional<Vec3>& size) {
  if (!size) return;
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite((*size)[i]) || (*size)[i] <= 0.0) {
      throw std::invalid_argument(field + ": sizes must be positive metres (got " +
                                  std::to_string((*size)[i]) + ")");
    }
  }
}

bool sharedEdge(const RegionSpec& a, const RegionSpec& b, double* length) {
  const double eps = 1e-6;
  double overlap = 0.0;
  if (std::abs(a.max.x() - b.min.x()) < eps || std::abs(b.max.x() - a.min.x()) < eps) {
    overlap = std::min(a.max.y(), b.max.y()) - std::max(a.min.y(), b.min.y());
  } else if (std::abs(a.max.y() - b.min.y()) < eps || std::abs(b.max.y() - a.min.y()) < eps) {
    overlap = std::min(a.max.x(), b.max.x()) - std::max(a.min.x(), b.min.x());
  }
  *length = overlap;
  return overlap > eps;
}

}  // namespace

void WorldSpec::validate() const {
  if (name.empty()) throw std::invalid_argument("name: must not be empty");
  if (!std::isfinite(wall_height_m) || wall_height_m < 2.2 || wall_height_m > 10.0) {
    throw std::invalid_argument("wall_height: must be within [2.2, 10] m");
  }
  if (!(occupancy_resolution_m >= 0.02 && occupancy_resolution_m <= 1.0)) {
    throw std::invalid_argument("occupancy_resolution: must be within [0.02, 1] m");
  }
  if (regions.empty()) throw std::invalid_argument("regions: at least one region is required");
  std::set<std::string> names;
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const auto& r = regions[i];
    const std::string f = "regions[" + std::to_string(i) + "]";
    if (r.name.empty()) throw std::invalid_argument(f + ".name: must not be empty");
    if (!names.insert(r.name).second) {
      throw std::invalid_argument(f + ".name: duplicate region name '" + r.name + "'");
    }
    if (r.kind != "room" && r.kind != "area") {
      throw std::invalid_argument(f + ".kind: must be room or area (got '" + r.kind + "')");
    }
    if (!(r.max.x() - r.min.x() >= 1.5) || !(r.max.y() - r.min.y() >= 1.5)) {
      throw std::invalid_argument(f +
                                  ".max: region must be at least 1.5 m on each side (min < max)");
    }
    if (r.max.x() - r.min.x() > 2000.0 || r.max.y() - r.min.y() > 2000.0) {
      throw std::invalid_argument(f + ".max: region larger than 2 km");
    }
    requireClass(f + ".ground", r.ground);
    if (indoor) requireClass(f + ".wall", r.wall);
    for (std::size_t j = 0; j < i; ++j) {
      const auto& o = regions[j];
      const double ox = std::min(r.max.x(), o.max.x()) - std::max(r.min.x(), o.min.x());
      const double oy = std::min(r.max.y(), o.max.y()) - std::max(r.min.y(), o.min.y());
      if (ox > 1e-6 && oy > 1e-6) {
        throw std::invalid_argument(f + ": region '" + r.name + "' overlaps region '" + o.name +
                                    "'");
      }
    }
    for (std::size_t g = 0; g < r.groups.size(); ++g) {
      const auto& group = r.groups[g];
      const std::string gf = f + ".groups[" + std::to_string(g) + "]";
      requireClass(gf + ".class", group.class_name);
      if (group.count < 0) throw std::invalid_argument(gf + ".count: must not be negative");
      if (!placements().count(group.placement)) {
        throw std::invalid_argument(gf + ".placement: unknown placement '" + group.placement +
                                    "' (one of " + joinSet(placements()) + ")");
      }
      requireSize(gf + ".size", group.size);
      if (!(group.clearance_m >= 0.0 && group.clearance_m < 10.0)) {
        throw std::invalid_argument(gf + ".clearance: must be within [0, 10) m");
      }
      if (!(group.aisle_m >= 2.0 && group.aisle_m <= 30.0)) {
        throw std::invalid_argument(gf + ".aisle: must be within [2, 30] m");
      }
      if (group.ground_relation && !LabelSpace::psg().predicateId(*group.ground_relation)) {
        throw std::invalid_argument(gf + ".ground_relation: unknown predicate '" +
                                    *group.ground_relation + "'");
      }
      for (std::size_t c = 0; c < group.children.size(); ++c) {
        const auto& child = group.children[c];
        const std::string cf = gf + ".children[" + std::to_string(c) + "]";
        requireClass(cf + ".class", child.class_name);
        if (!childRelations().count(child.relation)) {
          throw std::invalid_argument(cf + ".relation: unsupported relation '" + child.relation +
                                      "' (one of " + joinSet(childRelations()) + ")");
        }
        if (child.count < 0) throw std::invalid_argument(cf + ".count: must not be negative");
        if (!(child.probability >= 0.0 && child.probability <= 1.0)) {
          throw std::invalid_argument(cf + ".probability: must be within [0, 1]");
        }
        requireSize(cf + ".size", child.size);
        if (child.gap_m) {
          if (child.relation != "beside") {
            throw std::invalid_argument(cf + ".gap: only for relation 'beside', not '" +
                                        child.relation + "'");
          }
          const Vec2& gap = *child.gap_m;
          if (!(std::isfinite(gap.x()) && std::isfinite(gap.y()) && gap.x() >= 0.0 &&
                gap.y() >= gap.x() && gap.y() <= 5.0)) {
            throw std::invalid_argument(cf +
                                        ".gap: must be [min, max] with 0 <= min <= max <= 5 m");
          }
        }
        if (child.ground_relation && !LabelSpace::psg().predicateId(*child.ground_relation)) {
          throw std::invalid_argument(cf + ".ground_relation: unknown predicate '" +
                                      *child.ground_relation + "'");
        }
      }
    }
  }
  for (std::size_t i = 0; i < doors.size(); ++i) {
    const auto& d = doors[i];
    const std::string f = "doors[" + std::to_string(i) + "]";
    const auto find = [&](const std::string& n) -> const RegionSpec* {
      for (const auto& r : regions) {
        if (r.name == n) return &r;
      }
      std::string what = f;
      what += ".between: unknown region '";
      what += n;
      what += "'";
      throw std::invalid_argument(what);
    };
    const RegionSpec* a = find(d.region_a);
    const RegionSpec* b = find(d.region_b);
    if (a == b) throw std::invalid_argument(f + ".between: a door needs two different regions");
    if (!(d.width_m >= 0.7 && d.width_m <= 5.0)) {
      throw std::invalid_argument(f + ".width: must be within [0.7, 5] m");
    }
    if (!(d.offset >= 0.0 && d.offset <= 1.0)) {
      throw std::invalid_argument(f + ".offset: must be within [0, 1]");
    }
    double len = 0.0;
    if (!sharedEdge(*a, *b, &len) || len < d.width_m + 0.3) {
      throw std::invalid_argument(f + ".between: regions '" + a->name + "' and '" + b->name +
                                  "' do not share a wall long enough for the door");
    }
  }
}

// ---------------------------------------------------------------------------------------------
// YAML

namespace {

std::string where(const std::string& source, const YAML::Node& node, const std::string& field) {
  std::string s = source + ": " + field;
  const auto mark = node.Mark();
  if (mark.line >= 0) s += " (line " + std::to_string(mark.line + 1) + ")";
  return s;
}

template <typename T>
T scalar(const YAML::Node& node, const std::string& source, const std::string& field) {
  try {
    return node.as<T>();
  } catch (const YAML::Exception&) {
    throw std::invalid_argument(where(source, node, field) + ": expected a " +
                                (std::is_same_v<T, std::string> ? "string"
                                 : std::is_same_v<T, bool>      ? "boolean"
                                                                : "number"));
  }
}

Vec2 vec2(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (!node.IsSequence() || node.size() != 2) {
    throw std::invalid_argument(where(source, node, field) + ": expected [x, y]");
  }
  return Vec2(scalar<double>(node[0], source, field), scalar<double>(node[1], source, field));
}

Vec3 vec3(const YAML::Node& node, const std::string& source, const std::string& field) {
  if (!node.IsSequence() || node.size() != 3) {
    throw std::invalid_argument(where(source, node, field) + ": expected [x, y, z]");
  }
  return Vec3(scalar<double>(node[0], source, field), scalar<double>(node[1], source, field),
              scalar<double>(node[2], source, field));
}

void checkKeys(const YAML::Node& node, const std::set<std::string>& allowed,
               const std::string& source, const std::string& field) {
  if (!node.IsMap()) throw std::invalid_argument(where(source, node, field) + ": expected a map");
  for (const auto& kv : node) {
    const auto key = kv.first.as<std::string>();
    if (!allowed.count(key)) {
      std::string path = field;
      if (!path.empty()) path += '.';
      path += key;
      std::string what = where(source, kv.first, path);
      what += ": unknown key '";
      what += key;
      what += "'";
      throw std::invalid_argument(what);
    }
  }
}

}  // namespace

WorldSpec parseWorldSpec(const std::string& yaml_text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw std::invalid_argument(source + ": YAML syntax error at line " +
                                std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  checkKeys(
      root,
      {"name", "indoor", "wall_height", "ceiling", "occupancy_resolution", "regions", "doors"},
      source, "");
  WorldSpec spec;
  spec.source = source;
  spec.name = root["name"] ? scalar<std::string>(root["name"], source, "name") : "";
  if (root["indoor"]) spec.indoor = scalar<bool>(root["indoor"], source, "indoor");
  if (root["wall_height"]) {
    spec.wall_height_m = scalar<double>(root["wall_height"], source, "wall_height");
  }
  if (root["ceiling"]) spec.ceiling = scalar<bool>(root["ceiling"], source, "ceiling");
  if (root["occupancy_resolution"]) {
    spec.occupancy_resolution_m =
        scalar<double>(root["occupancy_resolution"], source, "occupancy_resolution");
  }
  const YAML::Node regions = root["regions"];
  if (!regions || !regions.IsSequence()) {
    throw std::invalid_argument(source + ": regions: expected a list of regions");
  }
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const YAML::Node r = regions[i];
    const std::string f = "regions[" + std::to_string(i) + "]";
    checkKeys(r, {"name", "kind", "min", "max", "ground", "wall", "groups"}, source, f);
    RegionSpec region;
    if (r["name"]) region.name = scalar<std::string>(r["name"], source, f + ".name");
    if (r["kind"]) region.kind = scalar<std::string>(r["kind"], source, f + ".kind");
    if (!r["min"] || !r["max"])
      throw std::invalid_argument(where(source, r, f) + ": min and max are required");
    region.min = vec2(r["min"], source, f + ".min");
    region.max = vec2(r["max"], source, f + ".max");
    if (r["ground"]) region.ground = scalar<std::string>(r["ground"], source, f + ".ground");
    if (r["wall"]) region.wall = scalar<std::string>(r["wall"], source, f + ".wall");
    const YAML::Node groups = r["groups"];
    if (groups) {
      if (!groups.IsSequence())
        throw std::invalid_argument(where(source, groups, f + ".groups") + ": expected a list");
      for (std::size_t g = 0; g < groups.size(); ++g) {
        const YAML::Node gn = groups[g];
        const std::string gf = f + ".groups[" + std::to_string(g) + "]";
        checkKeys(gn,
                  {"class", "count", "placement", "size", "ground_relation", "children",
                   "clearance", "aisle"},
                  source, gf);
        GroupSpec group;
        if (!gn["class"])
          throw std::invalid_argument(where(source, gn, gf + ".class") + ": required");
        group.class_name = scalar<std::string>(gn["class"], source, gf + ".class");
        if (gn["count"]) group.count = scalar<int>(gn["count"], source, gf + ".count");
        if (gn["placement"])
          group.placement = scalar<std::string>(gn["placement"], source, gf + ".placement");
        if (gn["size"]) group.size = vec3(gn["size"], source, gf + ".size");
        if (gn["clearance"])
          group.clearance_m = scalar<double>(gn["clearance"], source, gf + ".clearance");
        if (gn["aisle"]) group.aisle_m = scalar<double>(gn["aisle"], source, gf + ".aisle");
        if (gn["ground_relation"]) {
          group.ground_relation =
              scalar<std::string>(gn["ground_relation"], source, gf + ".ground_relation");
        }
        const YAML::Node children = gn["children"];
        if (children) {
          if (!children.IsSequence())
            throw std::invalid_argument(where(source, children, gf + ".children") +
                                        ": expected a list");
          for (std::size_t c = 0; c < children.size(); ++c) {
            const YAML::Node cn = children[c];
            const std::string cf = gf + ".children[" + std::to_string(c) + "]";
            checkKeys(
                cn, {"class", "relation", "count", "probability", "size", "gap", "ground_relation"},
                source, cf);
            ChildSpec child;
            if (!cn["class"])
              throw std::invalid_argument(where(source, cn, cf + ".class") + ": required");
            child.class_name = scalar<std::string>(cn["class"], source, cf + ".class");
            if (cn["relation"])
              child.relation = scalar<std::string>(cn["relation"], source, cf + ".relation");
            if (cn["count"]) child.count = scalar<int>(cn["count"], source, cf + ".count");
            if (cn["probability"])
              child.probability = scalar<double>(cn["probability"], source, cf + ".probability");
            if (cn["size"]) child.size = vec3(cn["size"], source, cf + ".size");
            if (cn["gap"]) child.gap_m = vec2(cn["gap"], source, cf + ".gap");
            if (cn["ground_relation"]) {
              child.ground_relation =
                  scalar<std::string>(cn["ground_relation"], source, cf + ".ground_relation");
            }
            group.children.push_back(child);
          }
        }
        region.groups.push_back(std::move(group));
      }
    }
    spec.regions.push_back(std::move(region));
  }
  if (const YAML::Node doors = root["doors"]) {
    if (!doors.IsSequence())
      throw std::invalid_argument(where(source, doors, "doors") + ": expected a list");
    for (std::size_t i = 0; i < doors.size(); ++i) {
      const YAML::Node d = doors[i];
      const std::string f = "doors[" + std::to_string(i) + "]";
      checkKeys(d, {"between", "width", "offset"}, source, f);
      const YAML::Node between = d["between"];
      if (!between || !between.IsSequence() || between.size() != 2) {
        throw std::invalid_argument(where(source, d, f + ".between") +
                                    ": expected [region, region]");
      }
      DoorSpec door;
      door.region_a = scalar<std::string>(between[0], source, f + ".between");
      door.region_b = scalar<std::string>(between[1], source, f + ".between");
      if (d["width"]) door.width_m = scalar<double>(d["width"], source, f + ".width");
      if (d["offset"]) door.offset = scalar<double>(d["offset"], source, f + ".offset");
      spec.doors.push_back(door);
    }
  }
  try {
    spec.validate();
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": " + e.what());
  }
  return spec;
}

WorldSpec loadWorldSpec(const std::filesystem::path& yaml_file) {
  std::string text;
  try {
    text = io::readFile(yaml_file);
  } catch (const std::exception& e) {
    throw std::invalid_argument(std::string("world spec: ") + e.what());
  }
  return parseWorldSpec(text, yaml_file.string());
}

WorldSpec resolveWorldSpec(const std::string& name_or_path) {
  const auto& names = presetNames();
  if (std::find(names.begin(), names.end(), name_or_path) != names.end()) {
    return presetSpec(name_or_path);
  }
  const std::filesystem::path p(name_or_path);
  if (p.extension() == ".yaml" || p.extension() == ".yml" || std::filesystem::exists(p)) {
    return loadWorldSpec(p);
  }
  return presetSpec(name_or_path);  // throws listing the presets
}

}  // namespace g2n::sim
