// Worlds: presets, ground-truth consistency, determinism, bad specs, placeObject.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <set>
#include <string>

#include "g2n/sim/occupancy_grid.hpp"
#include "g2n/sim/world_builder.hpp"
#include "g2n/sim/world_spec.hpp"

namespace g2n::sim {
namespace {

const LabelSpace& L() { return LabelSpace::psg(); }

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return "";
}

class PresetTest : public ::testing::TestWithParam<std::string> {};

TEST_P(PresetTest, BuildsWithConsistentGroundTruth) {
  const World w = buildWorld(GetParam(), 7);
  ASSERT_FALSE(w.objects.empty());
  EXPECT_GE(w.regions.size(), 2u);
  EXPECT_FALSE(w.relations.empty());
  EXPECT_FALSE(w.doors.empty());
  for (std::size_t i = 0; i < w.objects.size(); ++i) {
    const auto& o = w.objects[i];
    EXPECT_EQ(o.gt.instance, i + 1);
    EXPECT_TRUE(L().validClass(o.gt.class_id));
    EXPECT_EQ(L().className(o.gt.class_id), o.gt.class_name);
    EXPECT_TRUE((o.gt.aabb.max.array() >= o.gt.aabb.min.array()).all());
    EXPECT_TRUE(o.gt.centroid.allFinite());
  }
  // Every relation names existing objects; "on" subjects rest on their support.
  for (const auto& r : w.relations) {
    const WorldObject* s = w.find(r.subject);
    const WorldObject* o = w.find(r.object);
    ASSERT_NE(s, nullptr);
    ASSERT_NE(o, nullptr);
    EXPECT_NE(r.subject, r.object);
    EXPECT_EQ(L().predicateName(r.predicate), r.predicate_name);
    if (r.predicate_name == "on" || r.predicate_name == "in" || r.predicate_name == "parked on") {
      const double bottom = s->gt.aabb.min.z();
      bool rests = false;
      if (o->is_ground) {
        rests = std::abs(bottom) < 1e-6;
      } else {
        for (const auto& sup : o->supports) {
          const Vec2 c = s->gt.centroid.head<2>();
          rests = rests || (std::abs(bottom - sup.z) < 1e-6 && c.x() >= sup.min.x() - 1e-6 &&
                            c.x() <= sup.max.x() + 1e-6 && c.y() >= sup.min.y() - 1e-6 &&
                            c.y() <= sup.max.y() + 1e-6);
        }
      }
      EXPECT_TRUE(rests) << s->gt.class_name << " " << r.predicate_name << " " << o->gt.class_name
                         << " bottom " << bottom;
    }
  }
  // Regions cover the floor: every point of every floor / ground slab's top lies in a region.
  for (const auto& o : w.objects) {
    if (!o.is_ground) continue;
    const Aabb& b = o.gt.aabb;
    for (int iy = 0; iy <= 10; ++iy) {
      for (int ix = 0; ix <= 10; ++ix) {
        const Vec2 p(b.min.x() + 0.06 + (b.max.x() - b.min.x() - 0.12) * ix / 10.0,
                     b.min.y() + 0.06 + (b.max.y() - b.min.y() - 0.12) * iy / 10.0);
        EXPECT_TRUE(w.regionAt(p).has_value()) << o.gt.class_name << " at " << p.transpose();
      }
    }
  }
  // Doors / connections join existing regions.
  for (const auto& d : w.doors) {
    EXPECT_NE(w.region(d.region_a), nullptr);
    EXPECT_NE(w.region(d.region_b), nullptr);
    if (d.instance != 0) {
      EXPECT_EQ(w.find(d.instance)->gt.class_name, "door-stuff");
    }
  }
}

TEST_P(PresetTest, AllRegionsReachableForTheRobot) {
  const WorldSpec spec = presetSpec(GetParam());
  const World w = buildWorld(spec, 3);
  OccupancyOptions opt;
  opt.resolution_m = spec.occupancy_resolution_m;
  const OccupancyGrid grid = buildOccupancyGrid(w, opt);
  std::optional<Vec2> first;
  for (const auto& r : w.regions) {
    const Vec2 c = 0.25 * (r.polygon[0] + r.polygon[1] + r.polygon[2] + r.polygon[3]);
    const auto p = grid.nearestFree(c, 6.0);
    ASSERT_TRUE(p.has_value()) << "no free space near the centre of " << r.name;
    if (!first) {
      first = p;
      continue;
    }
    EXPECT_TRUE(grid.planPath(*first, *p).has_value()) << "region " << r.name << " unreachable";
  }
}

TEST_P(PresetTest, SameSeedSameWorldOtherSeedOtherWorld) {
  const World a = buildWorld(GetParam(), 11), b = buildWorld(GetParam(), 11);
  const World c = buildWorld(GetParam(), 12);
  ASSERT_EQ(a.objects.size(), b.objects.size());
  for (std::size_t i = 0; i < a.objects.size(); ++i) {
    EXPECT_EQ(a.objects[i].gt.class_id, b.objects[i].gt.class_id);
    EXPECT_EQ(a.objects[i].gt.centroid, b.objects[i].gt.centroid);
  }
  ASSERT_EQ(a.relations.size(), b.relations.size());
  bool differs = a.objects.size() != c.objects.size();
  for (std::size_t i = 0; !differs && i < a.objects.size(); ++i) {
    differs = a.objects[i].gt.centroid != c.objects[i].gt.centroid;
  }
  EXPECT_TRUE(differs);
}

INSTANTIATE_TEST_SUITE_P(Presets, PresetTest, ::testing::ValuesIn(presetNames()));

TEST(World, OfficeWingIsACorridorOfRoomsEachWithADoor) {
  const WorldSpec spec = presetSpec("office_wing");
  ASSERT_EQ(spec.regions.size(), 33u);
  EXPECT_EQ(spec.regions.front().name, "corridor");
  std::set<std::string> kinds;
  for (std::size_t i = 1; i < spec.regions.size(); ++i) {
    const auto& r = spec.regions[i];
    kinds.insert(r.name.substr(0, r.name.find_last_of(' ')));
    EXPECT_NEAR(r.max.x() - r.min.x(), 9.0, 1e-9) << r.name;
  }
  EXPECT_EQ(kinds, (std::set<std::string>{"office", "lab", "meeting room"}));
  ASSERT_EQ(spec.doors.size(), 32u);
  for (std::size_t i = 0; i < spec.doors.size(); ++i) {
    EXPECT_EQ(spec.doors[i].region_a, spec.regions[i + 1].name);
    EXPECT_EQ(spec.doors[i].region_b, "corridor");
  }
  const World w = buildWorld(spec, 1);
  EXPECT_GT(w.objects.size(), 400u);  // 32 furnished rooms
}

TEST(World, ApartmentHasFourRoomsDoorsAndLargeObjects) {
  const World w = buildWorld("apartment", 1);
  std::set<std::string> rooms;
  for (const auto& r : w.regions) rooms.insert(r.name);
  EXPECT_EQ(rooms, (std::set<std::string>{"bedroom", "bathroom", "living room", "kitchen"}));
  EXPECT_EQ(w.doors.size(), 3u);
  std::size_t large = 0;
  for (const auto& o : w.objects) large += (o.gt.is_large && L().isThing(o.gt.class_id)) ? 1 : 0;
  EXPECT_GE(large, 13u);
  for (const char* cls : {"bed", "couch", "refrigerator", "toilet", "tv", "dining table"}) {
    bool found = false;
    for (const auto& o : w.objects) found = found || o.gt.class_name == cls;
    EXPECT_TRUE(found) << cls;
  }
}

TEST(World, ObjectSizesAreRealistic) {
  const World w = buildWorld("lab", 5);
  for (const auto& o : w.objects) {
    const Vec3 s = o.gt.aabb.size();
    if (o.gt.class_name == "chair") {
      EXPECT_GT(s.z(), 0.8);
      EXPECT_LT(s.z(), 1.0);
    }
    if (o.gt.class_name == "dining table") {
      EXPECT_NEAR(s.z(), 0.74, 0.2);
    }
    if (o.gt.class_name == "cup") {
      EXPECT_LT(s.maxCoeff(), 0.15);
    }
  }
}

TEST(World, OutdoorSitesAreLarge) {
  const Aabb b = buildWorld("parking", 1).bounds();
  EXPECT_GE((b.max - b.min).head<2>().maxCoeff(), 150.0);
}

// Horizontal free gap between two objects' boxes (0 when they overlap on both axes).
double footprintGap(const Aabb& a, const Aabb& b) {
  const double gx = std::max({0.0, a.min.x() - b.max.x(), b.min.x() - a.max.x()});
  const double gy = std::max({0.0, a.min.y() - b.max.y(), b.min.y() - a.max.y()});
  return std::hypot(gx, gy);
}

TEST(World, ParkingLotsHaveVehiclesInNeighbouringBays) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const World w = buildWorld("parking", seed);
    std::set<std::uint64_t> parked;
    std::size_t neighbours = 0;
    for (const auto& r : w.relations) {
      const auto* s = w.find(r.subject);
      const auto* o = w.find(r.object);
      ASSERT_TRUE(s && o);
      if (r.predicate_name == "parked on") parked.insert(r.subject);
      const bool vehicles = (s->gt.class_name == "car" || s->gt.class_name == "truck") &&
                            (o->gt.class_name == "car" || o->gt.class_name == "truck");
      if (r.predicate_name != "beside" || !vehicles) continue;
      ++neighbours;
      // Side by side in the next bay: same heading, 0.5-0.9 m apart (boxes of axis-aligned
      // vehicles; the rows' headings are multiples of 90 degrees).
      EXPECT_NEAR(std::cos(s->yaw - o->yaw), 1.0, 1e-6) << "seed " << seed;
      const double gap = footprintGap(s->gt.aabb, o->gt.aabb);
      EXPECT_GE(gap, 0.5 - 1e-6) << "seed " << seed << " " << r.subject;
      EXPECT_LE(gap, 0.9 + 1e-6) << "seed " << seed << " " << r.subject;
    }
    // 3 lots x (10 cars with up to 2 neighbours, 2 trucks with up to 1).
    EXPECT_GE(neighbours, 40u) << "seed " << seed;
    for (const auto& o : w.objects) {
      if (o.gt.class_name == "car" || o.gt.class_name == "truck") {
        EXPECT_TRUE(parked.count(o.gt.instance)) << "seed " << seed << " " << o.gt.instance;
      }
    }
  }
}

// Lots are laid out as lots are: rows of bays along x, vehicles nose or tail to a 6 m aisle,
// neighbours in the same row, a cross aisle at both ends of every row.
TEST(World, ParkingLotsAreRowsOfBaysFacingAisles) {
  for (const std::uint64_t seed : {1u, 2u, 3u}) {
    const World w = buildWorld("parking", seed);
    std::size_t lots = 0;
    for (const auto& region : w.regions) {
      std::vector<const WorldObject*> vehicles;
      for (const auto& o : w.objects) {
        if ((o.gt.class_name == "car" || o.gt.class_name == "truck") && o.gt.region == region.id)
          vehicles.push_back(&o);
      }
      if (vehicles.empty()) continue;
      ++lots;
      Vec2 lo = Vec2::Constant(1e18), hi = Vec2::Constant(-1e18);
      for (const auto& p : region.polygon) {
        lo = lo.cwiseMin(p);
        hi = hi.cwiseMax(p);
      }
      // Rows: vehicles whose y extents overlap. Long axis across the row (along y).
      std::vector<std::pair<double, double>> spans;
      for (const auto* v : vehicles) {
        const Vec3 size = v->gt.aabb.size();
        EXPECT_GT(size.y(), size.x()) << "seed " << seed << " " << v->gt.instance;
        EXPECT_GE(v->gt.aabb.min.x(), lo.x() + 6.0 - 1e-6) << "seed " << seed;
        EXPECT_LE(v->gt.aabb.max.x(), hi.x() - 6.0 + 1e-6) << "seed " << seed;
        spans.emplace_back(v->gt.aabb.min.y(), v->gt.aabb.max.y());
      }
      std::sort(spans.begin(), spans.end());
      std::vector<std::pair<double, double>> rows = {spans.front()};
      for (const auto& s : spans) {
        if (s.first < rows.back().second) {
          rows.back().second = std::max(rows.back().second, s.second);
        } else {
          rows.push_back(s);
        }
      }
      EXPECT_GE(rows.size(), 2u) << "seed " << seed << " " << region.name;
      for (std::size_t r = 1; r < rows.size(); ++r) {
        // 6 m, less up to 0.3 m on either side where a car in the next bay is longer than the
        // run's first car (it is centred on that car's bay depth).
        EXPECT_GE(rows[r].first - rows[r - 1].second, 6.0 - 0.6 - 1e-6)
            << "seed " << seed << " " << region.name << " aisle " << r;
      }
    }
    EXPECT_EQ(lots, 3u) << "seed " << seed;
    // The next bay is along the row.
    for (const auto& r : w.relations) {
      const auto* s = w.find(r.subject);
      const auto* o = w.find(r.object);
      if (r.predicate_name != "beside" || s->gt.class_name != "car") continue;
      const Vec3 d = s->gt.centroid - o->gt.centroid;
      EXPECT_GT(std::abs(d.x()), std::abs(d.y())) << "seed " << seed << " " << r.subject;
    }
  }
}

TEST(WorldSpec, RowsPlacementParsesItsAisle) {
  const WorldSpec spec = parseWorldSpec(R"(
name: lot
indoor: false
regions:
  - name: lot
    kind: area
    min: [0, 0]
    max: [40, 24]
    ground: pavement-merged
    groups:
      - {class: car, count: 6, placement: rows, aisle: 7, clearance: 1.0}
)",
                                        "lot.yaml");
  EXPECT_DOUBLE_EQ(spec.regions[0].groups[0].aisle_m, 7.0);
  const World w = buildWorld(spec, 3);
  std::size_t cars = 0;
  for (const auto& o : w.objects) cars += o.gt.class_name == "car";
  EXPECT_EQ(cars, 6u);
}

TEST(World, PlaceObjectPutsATargetOnAnAnchor) {
  World w = buildWorld("apartment", 2);
  std::uint64_t table = 0;
  for (const auto& o : w.objects) {
    if (o.gt.class_name == "dining table") table = o.gt.instance;
  }
  ASSERT_NE(table, 0u);
  const std::size_t before = w.relations.size();
  const auto cup = placeObject(w, "cup", "on", table, 99);
  ASSERT_NE(w.find(cup), nullptr);
  EXPECT_EQ(w.find(cup)->gt.class_name, "cup");
  ASSERT_EQ(w.relations.size(), before + 1);
  EXPECT_EQ(w.relations.back().subject, cup);
  EXPECT_EQ(w.relations.back().object, table);
  EXPECT_NEAR(w.find(cup)->gt.aabb.min.z(), w.find(table)->gt.aabb.max.z(), 1e-6);
  const auto bag = placeObject(w, "backpack", "beside", table, 5);
  EXPECT_NEAR(w.find(bag)->gt.aabb.min.z(), 0.0, 1e-6);
  EXPECT_THROW(placeObject(w, "cup", "on", 999999, 1), std::invalid_argument);
  EXPECT_THROW(placeObject(w, "sofa", "on", table, 1), std::invalid_argument);
  EXPECT_THROW(placeObject(w, "cup", "under", table, 1), std::invalid_argument);
}

// ---- world specs ----

const char* kGoodSpec = R"(
name: tiny
indoor: true
regions:
  - name: a
    min: [0, 0]
    max: [5, 4]
    ground: floor-wood
    groups:
      - class: dining table
        count: 1
        placement: center
        children:
          - {class: cup, relation: on}
          - {class: chair, relation: in front of, count: 2}
  - name: b
    min: [5, 0]
    max: [9, 4]
doors:
  - {between: [a, b], width: 1.0}
)";

TEST(WorldSpec, ParsesAndBuildsAYamlSpec) {
  const WorldSpec spec = parseWorldSpec(kGoodSpec, "tiny.yaml");
  EXPECT_EQ(spec.name, "tiny");
  ASSERT_EQ(spec.regions.size(), 2u);
  EXPECT_EQ(spec.regions[0].groups[0].children.size(), 2u);
  const World w = buildWorld(spec, 1);
  std::size_t chairs = 0, cups = 0;
  for (const auto& o : w.objects) {
    chairs += o.gt.class_name == "chair";
    cups += o.gt.class_name == "cup";
  }
  EXPECT_EQ(chairs, 2u);
  EXPECT_EQ(cups, 1u);
  EXPECT_EQ(w.doors.size(), 1u);
}

TEST(WorldSpec, ChildGapAndGroundRelation) {
  const WorldSpec spec = parseWorldSpec(R"(
name: square
indoor: false
regions:
  - name: square
    kind: area
    min: [0, 0]
    max: [12, 12]
    ground: pavement-merged
    groups:
      - class: dining table
        count: 1
        placement: center
        children:
          - {class: bench, relation: beside, gap: [1.0, 1.2], ground_relation: on}
)",
                                        "gap.yaml");
  const auto& c = spec.regions[0].groups[0].children[0];
  ASSERT_TRUE(c.gap_m && c.ground_relation);
  EXPECT_EQ(*c.ground_relation, "on");
  for (const std::uint64_t seed : {1u, 2u, 3u, 4u}) {
    const World w = buildWorld(spec, seed);
    std::size_t benches = 0;
    for (const auto& r : w.relations) {
      const auto* s = w.find(r.subject);
      if (s->gt.class_name != "bench") continue;
      const auto* o = w.find(r.object);
      if (r.predicate_name == "beside") {
        ++benches;
        EXPECT_EQ(o->gt.class_name, "dining table");
        const double gap = footprintGap(s->gt.aabb, o->gt.aabb);
        EXPECT_GE(gap, 1.0 - 1e-6) << seed;
        EXPECT_LE(gap, 1.2 + 1e-6) << seed;
      } else {
        EXPECT_EQ(r.predicate_name, "on");
        EXPECT_EQ(o->gt.class_name, "pavement-merged");
      }
    }
    EXPECT_EQ(benches, 1u) << seed;
  }
}

TEST(WorldSpec, ExampleFilesInConfigParse) {
  for (const char* f : {"small_office.yaml", "garden.yaml"}) {
    const auto path = std::filesystem::path(G2N_SOURCE_DIR) / "config" / "worlds" / f;
    const WorldSpec spec = loadWorldSpec(path);
    EXPECT_NO_THROW(buildWorld(spec, 1)) << f;
  }
}

struct BadSpec {
  std::string from;
  std::string to;
  std::string expect;  // substring of the error
};

class BadSpecTest : public ::testing::TestWithParam<BadSpec> {};

TEST_P(BadSpecTest, GivesOneClearErrorNamingTheField) {
  std::string text = kGoodSpec;
  const auto& p = GetParam();
  const auto pos = text.find(p.from);
  ASSERT_NE(pos, std::string::npos) << p.from;
  text.replace(pos, p.from.size(), p.to);
  const std::string err = errorOf([&] { buildWorld(parseWorldSpec(text, "bad.yaml"), 1); });
  EXPECT_NE(err.find(p.expect), std::string::npos) << "error was: " << err;
  EXPECT_NE(err.find("bad.yaml"), std::string::npos) << "error was: " << err;
}

INSTANTIATE_TEST_SUITE_P(
    Errors, BadSpecTest,
    ::testing::Values(
        BadSpec{"class: dining table", "class: sofa",
                "regions[0].groups[0].class: unknown class 'sofa'"},
        BadSpec{"{class: cup, relation: on}", "{class: cup, relation: on, size: [0.1, -0.1, 0.1]}",
                "regions[0].groups[0].children[0].size: sizes must be positive"},
        BadSpec{"count: 1", "count: -2", "regions[0].groups[0].count: must not be negative"},
        BadSpec{"placement: center", "placement: floating", "regions[0].groups[0].placement"},
        BadSpec{"placement: center", "placement: rows\n        aisle: 1",
                "regions[0].groups[0].aisle: must be within [2, 30] m"},
        BadSpec{"relation: on}", "relation: under}", "regions[0].groups[0].children[0].relation"},
        BadSpec{"max: [9, 4]", "max: [4, 4]", "regions[1].max"},
        BadSpec{"min: [5, 0]", "min: [4, 0]", "overlaps region 'a'"},
        BadSpec{"between: [a, b]", "between: [a, c]", "doors[0].between: unknown region 'c'"},
        BadSpec{"ground: floor-wood", "ground: lava", "regions[0].ground: unknown class 'lava'"},
        BadSpec{"indoor: true", "indoor: maybe", "indoor"},
        BadSpec{"name: tiny", "name: tiny\ncolour: red", "unknown key 'colour'"},
        BadSpec{"count: 1", "count: 40", "cannot place 'dining table' #"},
        BadSpec{"min: [0, 0]", "min: [0, 0", "YAML syntax error"},
        BadSpec{"{class: cup, relation: on}", "{class: cup, relation: on, gap: [0.5, 0.9]}",
                "regions[0].groups[0].children[0].gap: only for relation 'beside'"},
        BadSpec{"{class: cup, relation: on}", "{class: cup, relation: beside, gap: [0.9, 0.5]}",
                "regions[0].groups[0].children[0].gap: must be [min, max]"},
        BadSpec{"{class: cup, relation: on}", "{class: cup, relation: beside, gap: [0.5]}",
                "regions[0].groups[0].children[0].gap"},
        BadSpec{"{class: cup, relation: on}", "{class: cup, relation: on, ground_relation: floats}",
                "regions[0].groups[0].children[0].ground_relation: unknown predicate 'floats'"}));

TEST(WorldSpec, MissingFileAndUnknownPresetAreClearErrors) {
  EXPECT_NE(
      errorOf([] { loadWorldSpec("/nonexistent/world.yaml"); }).find("/nonexistent/world.yaml"),
      std::string::npos);
  const std::string err = errorOf([] { resolveWorldSpec("moon"); });
  EXPECT_NE(err.find("unknown preset 'moon'"), std::string::npos) << err;
  EXPECT_NE(err.find("apartment"), std::string::npos) << err;
}

}  // namespace
}  // namespace g2n::sim
