# graph2nav run: the default pipeline configuration (the built-in defaults, spelled out).
# `graph2nav run --config FILE` reads a file like this one; every key is optional, unknown keys are
# errors. Each run writes the config it used to <out>/config.yaml (and into run.json).
projector:
  pixel_stride: 1            # take every n-th pixel in u and v (RGB-D)
  lidar_point_stride: 1
  min_score: 0               # drop points on 2D segments scoring below this
map:
  # auto (or left out): 0.05 m for an RGB-D camera; for a LiDAR-camera rig the LiDAR's point
  # spacing at 10 m measured on the first sweep, within 0.05-0.2 m (the simulated 360 x 59 deg,
  # 20k-point LiDAR: 0.17 m in theory, 0.2 m on the outdoor tours' first sweeps). A number here
  # always wins; run.json records the value used.
  voxel_size_m: auto
  p_correct: 0.7             # label-fusion confusion model: P(2D label right)
  scale_by_score: true
  point_quantum_m: 0         # 0 = voxel_size_m / 16
  record_instance_evidence: true
objects:
  tolerance_voxels: 1
  min_voxels: 8
  things_are_objects: true
  stuff_object_classes: [banner, blanket, cardboard, counter, curtain, door-stuff, flower, fruit, house, light, mirror-stuff, pillow, shelf, stairs, tent, towel, window-blind, window-other, tree-merged, fence-merged, cabinet-merged, table-merged, paper-merged, food-other-merged, rock-merged, rug-merged, building-other-merged]
  excluded_classes: []
  min_probability: 0
  split_instances: true
  min_split_keyframes: 2
  split_fraction: 0.5
  split_segments: true       # cut components where separated same-class segments of one keyframe show two objects
  segment_samples: 64        # stored points sampled per segment for that
  segment_min_samples: 6     # samples of each segment inside a part to count
  segment_gap_voxels: 2      # two segments are apart when their bodies are more than this apart
  segment_min_support: 2     # keyframes that must agree with a cut
  segment_majority: 0.75     # share of a segment's samples on its side to agree
graph:
  relations: fused           # 2d | 3d | fused
  no_fusion: false           # single-keyframe baseline (see graph_builder.hpp)
  max_samples_per_segment: 64
  min_overlap_points: 3
  min_overlap_fraction: 0.3
  label_check: true
  label_check_min_confidence: 0.6
  label_check_min_observations: 3
  min_support: 1
  min_confidence: 0.2
  tie_margin: 0.1
  geometry_only_predicates: [on, in]
  front_min_concentration: 0.5   # "in front of" needs views from one side (graph_builder.hpp)
  min_observations: 1
  min_views: 2               # keyframes whose 2D segment was associated with an object
  centroid_from_aabb: true
  box_trim_fraction: 0.04    # voxels left out at each end per axis for the object box (object_box.hpp)
  large_min_extent_m: 1
  amodal_centroids: false    # complete one-sided objects with class sizes (docs/amodal_centroids.md)
  small_object_evidence: false   # keep 2D "cup on table" on the large object (graph_builder.hpp)
  small_evidence_min_support: 2  # keyframes a small-object relation needs to be listed
  amodal:
    min_view_concentration: 0.7  # views must come from one side (mean unit view vector length)
    min_axis_alignment: 0.25     # footprint axes facing the view this much are completed
    max_oversize_ratio: 1.5      # objects larger than the prior by this: no completion
    min_points: 5
    yaw_step_deg: 1              # footprint yaw search step (after a 5-degree pass)
    extent_trim_fraction: 0.02   # points left out at each end for the observed extents
  geometry:
    contact_tolerance_m: 0.12
    min_support_overlap: 0.3
    in_min_containment: 0.8
    in_min_container_ratio: 1.2  # container wider than its content along x and y (no car in a car)
    in_stuff_containers: [shelf, cabinet-merged]  # stuff that holds things (not a fence's box)
    over_max_gap_m: 2
    beside_max_gap_m: 0.6
    beside_max_extent_ratio: 6
    front_max_gap_m: 1
    front_lateral_margin_m: 0.3
  regions:
    cell_size_m: 0.1
    door_max_width_m: 1.1
    min_region_area_m2: 1.5
    max_object_distance_m: 1
    indoor_floor_classes: [floor-wood, floor-other-merged, rug-merged, carpet, stairs]
    outdoor_ground_classes: [pavement-merged, grass-merged, dirt-merged, sand, gravel, playingfield, snow, platform, railroad]
    road_classes: [road]
    separator_classes: [wall-brick, wall-stone, wall-tile, wall-wood, wall-other-merged, fence-merged, building-other-merged, house]
    door_classes: [door-stuff, door]
region_interval: 50          # keyframes between region updates (0: only at the end)
