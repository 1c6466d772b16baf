#pragma once
// A small furnished room made of axis-aligned boxes, ray-cast analytically: the fixed benchmark
// on which the PSG emulator's noise profiles are calibrated (single-frame relation accuracy and
// single-image centroid error), used by its tests and benchmark. Independent of the procedural
// worlds and the Embree renderer, so the calibration does not move when those change.

#include <cstdint>
#include <string>
#include <vector>

#include "g2n/core/label_space.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/sim/psg_emulator.hpp"

namespace g2n::sim {

struct CalibrationPart {
  std::uint64_t instance = 0;  // GtObject::instance the part belongs to
  Aabb box;                    // world frame
};

struct CalibrationScene {
  std::vector<CalibrationPart> parts;  // every solid (things and stuff slabs)
  io::GroundTruth gt;                  // objects (centroid: volume-weighted over parts), relations
  PinholeCamera camera;
  std::vector<Isometry3> views;  // T_world_camera, 1.0 m high, 10 deg down, 1-8 m from what
                                 // they face (like the simulated tours)
};

// An 8 m x 6 m x 3 m room: floor, walls, ceiling, a dining table with four chairs and a laptop,
// cup and bottle on it, a desk (second dining table) with a chair, book and keyboard, a couch with
// a potted plant beside it, a cabinet with a tv, a backpack. `num_views` seeded camera poses.
// Throws std::invalid_argument when `labels` lacks one of the PSG classes or predicates it uses.
CalibrationScene makeCalibrationRoom(const LabelSpace& labels, std::uint64_t seed,
                                     std::size_t num_views, int width = 640, int height = 480);

// The outdoor counterpart, for the LiDAR-camera environments: a 75 m x 50 m parking lot on
// pavement with three rows of bays (2.4-2.6 m bays, cars 1.75-1.9 m wide, so neighbours stand
// 0.5-0.9 m apart; two trucks), each vehicle "beside" the one in the next bay, and a line of trees
// with benches beside three of them. Views as the outdoor tours' camera sees it (the simulator's
// 640 x 480, 90 deg camera, 1.0 m high, 10 deg down), driving the lot's aisles: an eye within 1 m
// of an aisle's centre line, looking along it (+-0.35 rad). No sky: rays that leave the lot hit
// nothing (instance 0, depth 0), as in the simulator. Only relations between large objects (what
// outdoor Table II evaluates) are annotated.
//
// `views` = kAcrossRows instead puts the eye in the same aisles but heads it across the rows
// (along the cars' length, +-0.35 rad), so neighbouring cars are seen nose- or tail-on, side by
// side in the image: how the parking world's tours saw their cars while its lots were a grid of
// 3-car islands (before session 9; docs/RESULTS.md, session 8, outdoor). The calibration uses
// kAlongAisles, the view of a real lot, which the parking world's rows of bays now give too.
enum class LotViews { kAlongAisles, kAcrossRows };
CalibrationScene makeCalibrationLot(const LabelSpace& labels, std::uint64_t seed,
                                    std::size_t num_views, LotViews views = LotViews::kAlongAisles);

// Nearest-hit ray casting of the scene's boxes from view `view`: true instance ids and depth.
TrueFrame renderCalibrationView(const CalibrationScene& scene, std::size_t view, KeyframeId frame);

}  // namespace g2n::sim
