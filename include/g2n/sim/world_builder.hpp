#pragma once
// Seeded procedural layout of a WorldSpec into a World: rooms with floors, walls (with door
// openings), ceilings; furniture and small objects from class templates (real-world sizes in
// metres, jittered); ground-truth relations from the placement rules.
//
// Typical use (object-search episodes):
//   sim::World world = sim::buildWorld(sim::presetSpec("apartment"), seed);
//   auto target = sim::placeObject(world, "cup", "on", world_anchor_instance, seed2);
//   sim::Renderer renderer(world);            // commits the scene: add objects before this
//   sim::OccupancyGrid grid = sim::buildOccupancyGrid(world, {});

#include <cstdint>
#include <optional>
#include <string>

#include "g2n/core/label_space.hpp"
#include "g2n/sim/world.hpp"
#include "g2n/sim/world_spec.hpp"

namespace g2n::sim {

// Same (spec, seed) → identical world. Throws std::invalid_argument naming the spec field when
// objects cannot be placed without overlap, or the spec is invalid.
World buildWorld(const WorldSpec& spec, std::uint64_t seed,
                 const LabelSpace& labels = LabelSpace::psg());

// Preset name or .yaml path.
World buildWorld(const std::string& name_or_path, std::uint64_t seed,
                 const LabelSpace& labels = LabelSpace::psg());

// Adds one object of class `class_name` related to `anchor_instance` by `relation` ("on", "in",
// "beside", "in front of", "leaning on") — e.g. a search target cup on a table — without
// overlapping existing objects. Returns the new instance, or throws std::invalid_argument when the
// class/relation/anchor is unknown or std::runtime_error when no free spot exists.
std::uint64_t placeObject(World& world, const std::string& class_name, const std::string& relation,
                          std::uint64_t anchor_instance, std::uint64_t seed,
                          const LabelSpace& labels = LabelSpace::psg());

// True when the class has a geometry template (others need an explicit size and become boxes).
bool hasTemplate(const std::string& class_name);

}  // namespace g2n::sim
