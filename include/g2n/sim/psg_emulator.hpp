#pragma once
// The 2D panoptic scene graph emulator: the stand-in for PSGFormer. From what the renderer knows
// about a camera frame (true instance image and depth) and the world's ground truth it produces a
// PanopticGraph2D with the errors of a NoiseProfile (missed and hallucinated detections, mask
// errors, class and predicate confusion, spurious relations). Output segment ids are fresh per
// frame (1, 2, ...), never the ground-truth instance ids.

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "g2n/core/image.hpp"
#include "g2n/core/keyframe.hpp"
#include "g2n/core/label_space.hpp"
#include "g2n/core/panoptic_graph.hpp"
#include "g2n/core/pinhole_camera.hpp"
#include "g2n/core/transform.hpp"
#include "g2n/io/sequence.hpp"
#include "g2n/sim/noise_profile.hpp"

namespace g2n::sim {

// What the renderer knows about one camera frame.
struct TrueFrame {
  KeyframeId frame = 0;
  PinholeCamera camera;
  Isometry3 T_world_camera = Isometry3::Identity();
  SegmentIdImage instance_ids;  // per pixel: io::GtObject::instance of the surface hit (stuff
                                // included), 0 = nothing hit
  DepthImage depth_m;           // true, noise-free depth along the optical axis
};

// True pixels both objects of a true relation need in a frame to "appear" for the single-frame
// relation statistic (true_relations_appearing): 32² = 1024, COCO's bound between small and
// medium objects at PSG's ~640×480 images (PSG's images and annotations are COCO's). The same
// rule is eval's 2D-graph baseline (eval::EvalConfig::appear_min_pixels, docs/RESULTS.md).
inline constexpr int kAppearMinPixels = 1024;

// What one emulate() call did, for tests and docs. Counts are per frame; add them up over frames.
struct EmulationStats {
  // things
  std::size_t visible_things = 0;   // true things with >= visible_min_pixels
  std::size_t detected_things = 0;  // of those, emitted as a segment (after mask errors)
  std::size_t confused_things = 0;  // detected with a wrong class
  std::size_t bled_things = 0;      // detected things whose mask bled into the background
  std::size_t fragments = 0;        // extra segments split off detected things
  std::size_t false_positives = 0;  // hallucinated segments
  // stuff
  std::size_t visible_stuff_classes = 0;
  std::size_t detected_stuff_classes = 0;
  // relations
  std::size_t true_relations_visible = 0;  // GT relations whose subject and object are visible
  // Of those, judged on the final output as `graph2nav eval`'s 2D-graph baseline judges one
  // keyframe (docs/RESULTS.md): emitted = some relation joins a segment of the subject and a
  // segment of the object (either direction); correct = the highest-scoring of those carries the
  // true predicate in the true direction ("beside" is symmetric). A missed object is wrong.
  // correct / visible is the single-frame relation accuracy (paper Table II baseline).
  std::size_t true_relations_emitted = 0;
  std::size_t true_relations_correct = 0;
  // The same statistic over the true relations whose two objects both have >= kAppearMinPixels
  // true pixels (the paper's "keyframes in which both objects appear", docs/RESULTS.md).
  std::size_t true_relations_appearing = 0;
  std::size_t true_relations_appearing_correct = 0;
  std::size_t predicate_confusions = 0;  // emitted with a confused predicate
  std::size_t spurious_relations = 0;    // emitted between pairs with no true relation
  std::size_t relations_emitted = 0;     // all relations in the output

  EmulationStats& operator+=(const EmulationStats& o);
};

// Where each output segment came from.
struct SegmentSource {
  std::uint64_t instance = 0;     // GT instance (for stuff: one of the merged instances); 0 = FP
  ClassId true_class = kNoClass;  // kNoClass for false positives
  bool fragment = false;          // split off the main segment of `instance`
};

struct EmulationResult {
  PanopticGraph2D graph;
  std::vector<SegmentSource> sources;  // parallel to graph.segments
  // True instances (things and stuff) with >= visible_min_pixels pixels in the frame, ascending:
  // the objects that "appear" in this keyframe.
  std::vector<std::uint64_t> visible_instances;
  // True pixels of each visible instance (parallel to visible_instances): what the 2D-graph
  // baseline's "appear" threshold is judged on (eval::EvalOptions::appear_min_pixels).
  std::vector<int> visible_pixels;
  EmulationStats stats;
};

// One line of gt/frames.jsonl (written by sim::simulate, read by eval/frame_truth.hpp): what
// the emulator knows about keyframe `frame`'s 2D graph, without the trailing newline:
//   {"frame": 12, "visible": [3, 7, 9], "pixels": [4100, 77, 1520], "segments": [7, 0, 3]}
// "visible": result.visible_instances; "pixels": their true pixel counts (result.visible_pixels);
// "segments": the true instance of each output segment, in psg/NNNNNN.json segments_info order
// (0 = hallucinated; a fragment names its object).
std::string frameTruthJsonLine(KeyframeId frame, const EmulationResult& result);

class PsgEmulator {
 public:
  // Validates the profile and resolves its class and predicate names in `labels` (kept by
  // reference: it must outlive the emulator). Throws std::invalid_argument on a bad profile or a
  // name the label space lacks.
  PsgEmulator(const NoiseProfile& profile, const LabelSpace& labels, std::uint64_t seed);

  // Deterministic in (seed, frame.frame): frames may be emulated in any order, any number of
  // times. Throws std::invalid_argument on bad input (image sizes that differ from each other or
  // from the camera, an instance id in the image that gt.objects lacks, a relation naming an
  // unknown instance, an invalid pose).
  PanopticGraph2D emulate(const TrueFrame& frame, const io::GroundTruth& gt) const;
  EmulationResult emulateWithStats(const TrueFrame& frame, const io::GroundTruth& gt) const;

  const NoiseProfile& profile() const { return profile_; }
  std::uint64_t seed() const { return seed_; }

 private:
  struct Resolved {
    std::vector<std::vector<std::pair<ClassId, double>>> class_confusions;  // per class
    std::vector<std::vector<std::pair<PredicateId, double>>> predicate_confusions;
    std::vector<PredicateId> spurious_predicates;
  };

  NoiseProfile profile_;
  const LabelSpace& labels_;
  std::uint64_t seed_;
  Resolved resolved_;
};

}  // namespace g2n::sim
