// Built-in world presets (WorldSpecs). Sizes in metres; object sizes come from the class
// templates unless a group gives one.
#include <stdexcept>
#include <string>

#include "g2n/sim/world_spec.hpp"

namespace g2n::sim {

namespace {

ChildSpec child(std::string cls, std::string rel, int count = 1, double p = 1.0,
                const std::optional<Vec3>& size = std::nullopt) {
  ChildSpec c;
  c.class_name = std::move(cls);
  c.relation = std::move(rel);
  c.count = count;
  c.probability = p;
  c.size = size;
  return c;
}

GroupSpec group(std::string cls, int count, std::string placement,
                std::vector<ChildSpec> children = {},
                const std::optional<Vec3>& size = std::nullopt, double clearance = 0.3) {
  GroupSpec g;
  g.class_name = std::move(cls);
  g.count = count;
  g.placement = std::move(placement);
  g.children = std::move(children);
  g.size = size;
  g.clearance_m = clearance;
  return g;
}

// A vehicle in the next parking bay: bays are 2.4-2.6 m wide, so two parked cars (1.75-1.9 m)
// stand 0.5-0.9 m apart, side by side, facing the same way, both parked on the lot's pavement.
ChildSpec nextBay(std::string cls, int count, double p) {
  ChildSpec c = child(std::move(cls), "beside", count, p);
  c.gap_m = Vec2(0.5, 0.9);
  c.ground_relation = "parked on";
  return c;
}

GroupSpec onGround(GroupSpec g, std::string relation) {
  g.ground_relation = std::move(relation);
  return g;
}

RegionSpec room(std::string name, const Vec2& min, const Vec2& max, std::string ground,
                std::vector<GroupSpec> groups, std::string kind = "room") {
  RegionSpec r;
  r.name = std::move(name);
  r.kind = std::move(kind);
  r.min = min;
  r.max = max;
  r.ground = std::move(ground);
  r.groups = std::move(groups);
  return r;
}

DoorSpec door(std::string a, std::string b, double width = 1.0, double offset = 0.5) {
  DoorSpec d;
  d.region_a = std::move(a);
  d.region_b = std::move(b);
  d.width_m = width;
  d.offset = offset;
  return d;
}

std::vector<ChildSpec> deskClutter() {
  return {child("chair", "in front of"),
          child("laptop", "on", 1, 0.7),
          child("tv", "on", 1, 0.4, Vec3(0.08, 0.6, 0.38)),
          child("keyboard", "on", 1, 0.5),
          child("mouse", "on", 1, 0.4),
          child("cup", "on", 1, 0.5),
          child("book", "on", 2, 0.4),
          child("bottle", "on", 1, 0.4),
          child("backpack", "leaning on", 1, 0.3)};
}

// The lab's room kinds, shared with the office wing.
RegionSpec officeRoom(std::string name, const Vec2& min, const Vec2& max) {
  return room(std::move(name), min, max, "floor-wood",
              {group("dining table", 3, "wall", deskClutter(), Vec3(0.75, 1.4, 0.74), 0.3),
               group("shelf", 2, "wall", {child("book", "in", 4, 0.7)}),
               group("potted plant", 1, "wall"), group("clock", 1, "wall_mounted")});
}

RegionSpec labRoom(std::string name, const Vec2& min, const Vec2& max) {
  return room(
      std::move(name), min, max, "floor-other-merged",
      {group(
           "dining table", 3, "grid",
           {child("chair", "in front of", 2), child("laptop", "on", 1, 0.6),
            child("bottle", "on", 2, 0.5), child("cup", "on", 1, 0.5), child("book", "on", 1, 0.5)},
           Vec3(0.8, 1.8, 0.9), 0.3),
       group("cabinet-merged", 2, "wall", {child("microwave", "on", 1, 0.5)}),
       group("shelf", 2, "wall", {child("book", "in", 3, 0.6), child("bottle", "in", 1, 0.5)}),
       group("refrigerator", 1, "wall"), group("tv", 1, "wall_mounted"),
       group("potted plant", 1, "wall", {}, std::nullopt, 0.1)});
}

RegionSpec meetingRoom(std::string name, const Vec2& min, const Vec2& max) {
  return room(
      std::move(name), min, max, "floor-wood",
      {group("dining table", 1, "center",
             {child("chair", "in front of", 4), child("laptop", "on", 2, 0.6),
              child("cup", "on", 2, 0.5), child("bottle", "on", 1, 0.5), child("light", "over")},
             Vec3(1.0, 2.4, 0.74), 0.4),
       group("tv", 1, "wall_mounted"), group("potted plant", 1, "wall")});
}

RegionSpec corridor(std::string name, const Vec2& min, const Vec2& max, int plants) {
  return room(std::move(name), min, max, "floor-other-merged",
              {group("potted plant", plants, "wall", {}, std::nullopt, 0.2),
               group("clock", 1, "wall_mounted")});
}

WorldSpec lab() {
  WorldSpec w;
  w.name = "lab";
  w.indoor = true;
  w.regions = {officeRoom("office", {0, 0}, {9, 6.5}), labRoom("lab", {9, 0}, {18, 6.5}),
               corridor("corridor", {0, 6.5}, {18, 9}, 2),
               meetingRoom("meeting room", {0, 9}, {7, 13.5})};
  w.doors = {door("office", "corridor", 1.0, 0.3), door("lab", "corridor", 1.0, 0.7),
             door("meeting room", "corridor", 1.0, 0.6), door("office", "lab", 1.0, 0.5)};
  return w;
}

// A floor of an office building that a robot explores room after room: a corridor with
// kOfficeWingPairs rooms on each side, the lab's three room kinds in turn. Its map keeps growing
// in extent for the first ~2,000 keyframes of a tour, which is what the growth benchmark needs
// (the lab's map stops growing after its first tour; later keyframes only revisit).
constexpr int kOfficeWingPairs = 16;
constexpr double kOfficeWingRoomWidth = 9.0;

WorldSpec officeWing() {
  WorldSpec w;
  w.name = "office_wing";
  w.indoor = true;
  const double length = kOfficeWingPairs * kOfficeWingRoomWidth;
  w.regions.push_back(corridor("corridor", {0, 6.5}, {length, 9}, kOfficeWingPairs));
  for (int i = 0; i < 2 * kOfficeWingPairs; ++i) {
    const bool south = i % 2 == 0;
    const int pair = i / 2;  // rooms 2k and 2k + 1 face each other across the corridor
    const double x0 = pair * kOfficeWingRoomWidth;
    const Vec2 lo(x0, south ? 0.0 : 9.0), hi(x0 + kOfficeWingRoomWidth, south ? 6.5 : 15.5);
    const std::string name = std::to_string(i + 1);
    switch (i % 3) {
      case 0:
        w.regions.push_back(officeRoom("office " + name, lo, hi));
        break;
      case 1:
        w.regions.push_back(labRoom("lab " + name, lo, hi));
        break;
      default:
        w.regions.push_back(meetingRoom("meeting room " + name, lo, hi));
        break;
    }
    w.doors.push_back(door(w.regions.back().name, "corridor", 1.0, i % 4 < 2 ? 0.3 : 0.7));
  }
  return w;
}

WorldSpec cafeteria() {
  WorldSpec w;
  w.name = "cafeteria";
  w.indoor = true;
  w.wall_height_m = 3.2;
  w.regions = {
      room("dining hall", {0, 0}, {24, 15}, "floor-other-merged",
           {group("dining table", 12, "grid",
                  {child("chair", "in front of", 4, 0.9), child("cup", "on", 2, 0.5),
                   child("bowl", "on", 1, 0.5), child("bottle", "on", 1, 0.4)},
                  Vec3(0.9, 1.6, 0.75), 0.6),
            group("potted plant", 4, "wall"), group("clock", 1, "wall_mounted")}),
      room("rest area", {0, 15}, {12, 24}, "floor-wood",
           {group("couch", 3, "wall", {child("pillow", "on", 2, 0.6)}),
            group("table-merged", 1, "center", {child("net", "on")}, std::nullopt, 1.0),
            group("dining table", 1, "center",
                  {child("cup", "on", 1, 0.6), child("book", "on", 1, 0.5)}, Vec3(0.6, 1.1, 0.45),
                  0.6),
            group("potted plant", 2, "wall"), group("tv", 1, "wall_mounted")}),
      room("kitchen", {12, 15}, {24, 24}, "wall-tile",
           {group("counter", 2, "wall",
                  {child("microwave", "on", 1, 0.8), child("toaster", "on", 1, 0.5),
                   child("bottle", "on", 2, 0.5), child("bowl", "on", 2, 0.5)}),
            group("refrigerator", 2, "wall"), group("oven", 1, "wall"), group("sink", 1, "wall")}),
  };
  w.doors = {door("dining hall", "rest area", 2.0, 0.5), door("dining hall", "kitchen", 1.2, 0.3),
             door("rest area", "kitchen", 1.0, 0.5)};
  return w;
}

WorldSpec apartment() {
  WorldSpec w;
  w.name = "apartment";
  w.indoor = true;
  w.regions = {
      room("bedroom", {0, 0}, {4.5, 4.5}, "floor-wood",
           {group("bed", 1, "wall", {child("pillow", "on", 2), child("teddy bear", "on", 1, 0.4)},
                  std::nullopt, 0.4),
            group("cabinet-merged", 1, "wall",
                  {child("book", "on", 1, 0.7), child("cell phone", "on", 1, 0.5),
                   child("clock", "on", 1, 0.4, Vec3(0.06, 0.15, 0.15))},
                  Vec3(0.45, 0.5, 0.55), 0.2),
            group("shelf", 1, "wall", {child("book", "in", 4, 0.8)}),
            group("potted plant", 1, "wall", {}, std::nullopt, 0.1)}),
      room("bathroom", {0, 4.5}, {4.5, 8}, "wall-tile",
           {group("toilet", 1, "wall", {}, std::nullopt, 0.2),
            group("sink", 1, "wall", {}, std::nullopt, 0.2), group("towel", 1, "wall_mounted"),
            group("mirror-stuff", 1, "wall_mounted")}),
      room("living room", {4.5, 0}, {11, 8}, "floor-wood",
           {group("couch", 1, "wall",
                  {child("pillow", "on", 2, 0.8), child("remote", "on", 1, 0.5)}),
            group("cabinet-merged", 1, "wall", {child("tv", "on"), child("vase", "on", 1, 0.4)},
                  Vec3(0.45, 1.4, 0.55)),
            group("dining table", 1, "center",
                  {child("chair", "in front of", 4), child("bowl", "on", 1, 0.6),
                   child("bottle", "on", 1, 0.5), child("light", "over")},
                  Vec3(0.9, 1.4, 0.75), 0.3),
            group("dining table", 1, "center",
                  {child("book", "on", 1, 0.6), child("cup", "on", 1, 0.6),
                   child("remote", "on", 1, 0.4)},
                  Vec3(0.6, 1.1, 0.45), 0.5),
            group("shelf", 1, "wall", {child("book", "in", 4, 0.8), child("vase", "on", 1, 0.5)}),
            group("potted plant", 2, "wall", {}, std::nullopt, 0.1)}),
      room("kitchen", {11, 0}, {15, 8}, "wall-tile",
           {group("counter", 1, "wall",
                  {child("microwave", "on"), child("toaster", "on", 1, 0.6),
                   child("bottle", "on", 1, 0.6), child("bowl", "on", 1, 0.6),
                   child("cup", "on", 1, 0.6)}),
            group("refrigerator", 1, "wall"), group("oven", 1, "wall"),
            group("sink", 1, "wall", {}, Vec3(0.6, 0.8, 0.9))}),
  };
  w.doors = {door("bedroom", "living room", 1.0, 0.5), door("bathroom", "living room", 0.9, 0.5),
             door("living room", "kitchen", 1.2, 0.3)};
  return w;
}

WorldSpec courtyard() {
  WorldSpec w;
  w.name = "courtyard";
  w.indoor = false;
  w.ceiling = false;
  w.occupancy_resolution_m = 0.2;
  const double xs[4] = {0, 26, 34, 60};
  const double ys[4] = {0, 18, 26, 44};
  const char* names[3][3] = {{"south-west lawn", "south path", "south-east lawn"},
                             {"west path", "plaza", "east path"},
                             {"north-west lawn", "north path", "north-east lawn"}};
  for (int iy = 0; iy < 3; ++iy) {
    for (int ix = 0; ix < 3; ++ix) {
      const bool lawn = ix != 1 && iy != 1;
      const bool plaza = ix == 1 && iy == 1;
      std::vector<GroupSpec> groups;
      if (lawn) {
        groups = {group("tree-merged", 4, "scatter", {child("bench", "beside", 1, 0.4)},
                        std::nullopt, 0.6),
                  group("tree-merged", 4, "scatter", {}, Vec3(1.4, 1.4, 1.1), 0.4),
                  group("potted plant", 1, "scatter", {}, Vec3(0.9, 0.9, 1.2), 0.5)};
      } else if (plaza) {
        groups = {onGround(group("bench", 2, "wall", {child("backpack", "on", 1, 0.3)},
                                 std::nullopt, 0.2),
                           "on"),
                  group("potted plant", 2, "wall", {}, Vec3(0.8, 0.8, 1.3), 0.5),
                  group("umbrella", 1, "center", {}, std::nullopt, 1.0)};
      } else {
        groups = {onGround(group("bench", 2, "wall", {child("bicycle", "beside", 1, 0.3)}), "on"),
                  group("fire hydrant", 1, "wall", {}, std::nullopt, 0.2)};
      }
      w.regions.push_back(room(names[iy][ix], {xs[ix], ys[iy]}, {xs[ix + 1], ys[iy + 1]},
                               lawn ? "grass-merged" : "pavement-merged", groups, "area"));
    }
  }
  return w;
}

WorldSpec parking() {
  WorldSpec w;
  w.name = "parking";
  w.indoor = false;
  w.ceiling = false;
  w.occupancy_resolution_m = 0.25;
  const double xs[4] = {0, 74, 86, 160};
  const double ys[4] = {0, 44, 56, 100};
  const char* names[3][3] = {{"lot A", "south road", "lot B"},
                             {"west road", "junction", "east road"},
                             {"lot C", "north road", "building block"}};
  for (int iy = 0; iy < 3; ++iy) {
    for (int ix = 0; ix < 3; ++ix) {
      const bool road = ix == 1 || iy == 1;
      std::vector<GroupSpec> groups;
      if (road) {
        if (ix == 1 && iy == 1) {
          groups = {group("traffic light", 2, "wall", {}, std::nullopt, 0.3)};
        } else {
          groups = {group("stop sign", 1, "wall", {}, std::nullopt, 0.3),
                    group("fire hydrant", 1, "wall", {}, std::nullopt, 0.3),
                    group("tree-merged", 3, "wall", {}, std::nullopt, 0.5)};
        }
      } else if (ix == 2 && iy == 2) {
        // Benches stand in the trees' shade; bicycles are left beside benches.
        groups = {group("building-other-merged", 2, "center", {}, Vec3(16, 22, 12), 2.0),
                  group("house", 1, "center", {}, std::nullopt, 2.0),
                  group("tree-merged", 4, "scatter", {child("bench", "beside", 1, 0.6)},
                        std::nullopt, 1.0),
                  onGround(group("bench", 2, "scatter", {child("bicycle", "beside", 1, 0.5)},
                                 std::nullopt, 1.0),
                           "on")};
      } else {
        // Rows of bays facing 6 m aisles, as lots are laid out and driven. Parked vehicles come
        // in runs of neighbouring bays (a car with a car in the bay on either side, a truck with
        // a car beside it), an empty bay or so between runs (the clearance). Trees line the edge.
        groups = {onGround(group("car", 10, "rows", {nextBay("car", 2, 0.8)}, std::nullopt, 1.1),
                           "parked on"),
                  onGround(group("truck", 2, "rows", {nextBay("car", 1, 0.7)}, std::nullopt, 1.1),
                           "parked on"),
                  group("fence-merged", 2, "perimeter"),
                  group("parking meter", 2, "wall", {}, std::nullopt, 0.3),
                  group("tree-merged", 2, "wall", {}, std::nullopt, 1.0)};
      }
      w.regions.push_back(
          room(names[iy][ix], {xs[ix], ys[iy]}, {xs[ix + 1], ys[iy + 1]},
               road ? "road" : (ix == 2 && iy == 2 ? "grass-merged" : "pavement-merged"), groups,
               "area"));
    }
  }
  return w;
}

}  // namespace

const std::vector<std::string>& presetNames() {
  static const std::vector<std::string> names = {"lab",       "cafeteria", "apartment",
                                                 "courtyard", "parking",   "office_wing"};
  return names;
}

WorldSpec presetSpec(const std::string& name) {
  WorldSpec spec;
  if (name == "lab") {
    spec = lab();
  } else if (name == "cafeteria") {
    spec = cafeteria();
  } else if (name == "apartment") {
    spec = apartment();
  } else if (name == "courtyard") {
    spec = courtyard();
  } else if (name == "parking") {
    spec = parking();
  } else if (name == "office_wing") {
    spec = officeWing();
  } else {
    std::string list;
    for (const auto& n : presetNames()) list += (list.empty() ? "" : ", ") + n;
    throw std::invalid_argument("world: unknown preset '" + name + "' (presets: " + list +
                                "; or a path to a .yaml world spec)");
  }
  spec.source = "preset " + name;
  spec.validate();
  return spec;
}

}  // namespace g2n::sim
