# Typical object sizes per PSG class (graph2nav, issue 6): the priors of the amodal centroid
# estimate (include/g2n/graph/amodal_centroid.hpp, GraphBuilder option `amodal_centroids`).
#
# length_m >= width_m are the horizontal footprint (length along the object's long axis), height_m
# the vertical size. Classes are looked up by PSG class name; classes not listed get no amodal
# shift. Every entry names where its figures come from.
#
# KITTI figures: mean 3D box size of each KITTI object class over the KITTI 3D object training
# labels, as published with Frustum PointNets (Qi et al., CVPR 2018; `g_type_mean_size` in its
# models/model_util.py) and used by later KITTI detectors as anchor sizes.
#
# Not listed on purpose: truck (PSG's truck spans 5 m pick-ups to lorries; the KITTI Truck mean is a
# 10.1 m lorry, and a wrong length moves the centre by half the difference) and bus; indoor classes
# (furniture is seen from several sides, and sizes vary more than the missing depth).
format: g2n-class-sizes/1
classes:
  car:
    length_m: 3.88
    width_m: 1.63
    height_m: 1.53
    source: KITTI 3D object training labels, class Car, mean box (Frustum PointNets)
  person:
    length_m: 0.84
    width_m: 0.66
    height_m: 1.76
    source: KITTI 3D object training labels, class Pedestrian, mean box (Frustum PointNets)
  bicycle:
    length_m: 1.76
    width_m: 0.60
    height_m: 1.74
    source: >-
      KITTI 3D object training labels, class Cyclist, mean box (Frustum PointNets); the box holds
      bicycle and rider, so the height is a ridden bicycle's
