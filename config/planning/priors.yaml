# Commonsense priors for object search (graph2nav, issue 8).
#
# For each search target (a PSG class), how likely it is to be found near a large object of a
# given PSG class. Weights are relative: the heuristic planner normalises them over the large
# objects it knows, and the search scenarios place the target next to an anchor drawn with the same
# weights (so "placed by relational priors"). `place` says how the simulator puts the target
# there: on the anchor's top, beside it, or in front of it.
#
# PSG has no "desk": desks are "table-merged" (stuff) and kitchen/dining tables "dining table".
# Large classes not listed for a target get `default_weight`.
#
# `context` is the relational part: small objects that co-occur with the target. A large object
# that carries or stands beside one of them (a relation in the scene graph: "cup on
# dining_table_2", or through its relation group: "chair_5 in front of dining_table_2") has its
# weight multiplied by 1 + the boosts of the distinct context classes found there. Only the
# relations mode of the planner can see this (without relations it does not know what a small
# object stands on), and the search scenarios place the target with the same factor over the
# world's ground-truth relations, so the target is "placed by relational priors".
#
# Sources: everyday experience in offices and homes, as SayNav's LLM would rank them (SayNav
# paper, §4: "first check the desk and then the bed to find the laptop").
format: g2n-priors/1
default_weight: 0.02
targets:
  bottle:
    dining table: {weight: 0.30, place: on}
    table-merged: {weight: 0.25, place: on}
    counter: {weight: 0.25, place: on}
    refrigerator: {weight: 0.12, place: beside}
    sink: {weight: 0.08, place: beside}
    shelf: {weight: 0.06, place: on}
    cabinet-merged: {weight: 0.05, place: on}
    chair: {weight: 0.03, place: beside}
    couch: {weight: 0.03, place: beside}
    bed: {weight: 0.02, place: beside}
  backpack:
    chair: {weight: 0.35, place: beside}
    couch: {weight: 0.25, place: on}
    bed: {weight: 0.20, place: on}
    table-merged: {weight: 0.12, place: beside}
    dining table: {weight: 0.08, place: beside}
    shelf: {weight: 0.04, place: beside}
    cabinet-merged: {weight: 0.03, place: beside}
  cup:
    dining table: {weight: 0.30, place: on}
    table-merged: {weight: 0.25, place: on}
    counter: {weight: 0.25, place: on}
    sink: {weight: 0.10, place: beside}
    shelf: {weight: 0.05, place: on}
  laptop:
    table-merged: {weight: 0.40, place: on}
    dining table: {weight: 0.25, place: on}
    couch: {weight: 0.15, place: on}
    bed: {weight: 0.15, place: on}
  book:
    shelf: {weight: 0.35, place: on}
    table-merged: {weight: 0.25, place: on}
    bed: {weight: 0.15, place: on}
    couch: {weight: 0.10, place: on}
    dining table: {weight: 0.10, place: on}
context:
  # A water bottle stands where someone drinks or works: next to cups, glasses, bowls, a laptop.
  bottle: {cup: 1.5, wine glass: 1.5, bowl: 1.0, laptop: 1.0}
  # A backpack is left at the desk its owner works at: laptop, books, keyboard and mouse there.
  backpack: {laptop: 2.0, book: 1.0, keyboard: 1.0, mouse: 0.5}
