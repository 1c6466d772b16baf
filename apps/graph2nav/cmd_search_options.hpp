#pragma once
// Episode and planner flags shared by `graph2nav search` and `graph2nav search-bench`: the map's
// resolution and object sizes, and the heuristic planner's stop order and group options. Every
// flag starts at the config's default; a bad value is one error naming the flag and the field.
#include <CLI/CLI.hpp>
#include <stdexcept>
#include <string>
#include <utility>

#include "g2n/experiments/search_episode.hpp"

namespace g2n::cli {

struct SearchEpisodeFlags {
  experiments::SearchEpisodeConfig config;

  void add(CLI::App& sub) {
    auto& c = config;
    sub.add_option("--voxel-size", c.voxel_size_m, "Episode map voxel size (m)")
        ->capture_default_str();
    sub.add_option("--pixel-stride", c.pixel_stride, "Depth pixel stride of the episode pipeline")
        ->capture_default_str();
    sub.add_option("--min-voxels", c.min_voxels, "Voxels an object needs")->capture_default_str();
    sub.add_option("--context-min-voxels", c.context_min_voxels,
                   "Voxels an object of a context class (cup, laptop, keyboard …) needs (0: "
                   "--min-voxels)")
        ->capture_default_str();
    sub.add_option_function<std::string>(
           "--small-objects", [&c](const std::string& v) { c.small_object_evidence = v == "on"; },
           "2D small-object evidence on the large objects (\"cup on table\" before the cup is a "
           "3D object; read by the relations planner only): on | off")
        ->check(CLI::IsMember({"on", "off"}))
        ->default_str(c.small_object_evidence ? "on" : "off");
    sub.add_option("--small-objects-min-support", c.small_evidence_min_support,
                   "Keyframes a 2D small-object relation needs")
        ->capture_default_str();
    sub.add_option("--order", c.heuristic.order, "Heuristic stop order: greedy | tour")
        ->capture_default_str();
    sub.add_option("--tour-size", c.heuristic.tour_size, "Stops the tour order orders exactly")
        ->capture_default_str();
    sub.add_option("--group-look-fraction", c.heuristic.group_look_fraction,
                   "Looking time of each further object of a group stop, as a fraction")
        ->capture_default_str();
    sub.add_option("--group-inspect-range", c.group_inspect_range_m,
                   "A group stop inspects its other members from this close (m; 0: inspect range)")
        ->capture_default_str();
    sub.add_option_function<std::string>(
           "--viewpoints",
           [&c](const std::string& v) { c.weigh_viewpoints = v == "mass-per-time"; },
           "Where a stop stands: coverage (sees the most of the stop's objects, then nearest) | "
           "mass-per-time (most prior mass seen per second of driving and looking)")
        ->check(CLI::IsMember({"coverage", "mass-per-time"}))
        ->default_str(c.weigh_viewpoints ? "mass-per-time" : "coverage");
    sub.add_option_function<std::string>(
           "--member-credit",
           [&c](const std::string& v) { c.member_whole_footprint = v == "whole"; },
           "A group's look counts for a further member when its footprint is in range: nearest "
           "(its nearest point) | whole (its farthest corner)")
        ->check(CLI::IsMember({"nearest", "whole"}))
        ->default_str(c.member_whole_footprint ? "whole" : "nearest");
  }

  // The config's validate(), with the flag named in front of the field's message.
  void validate() const {
    static const std::pair<const char*, const char*> kFlags[] = {
        {"voxel_size_m", "--voxel-size"},
        {"pixel_stride", "--pixel-stride"},
        {"min_voxels", "--min-voxels"},
        {"small_evidence_min_support", "--small-objects-min-support"},
        {"order", "--order"},
        {"tour_size", "--tour-size"},
        {"group_look_fraction", "--group-look-fraction"},
        {"group_inspect_range_m", "--group-inspect-range"},
    };
    try {
      config.validate();
    } catch (const std::invalid_argument& e) {
      const std::string what = e.what();
      for (const auto& [field, flag] : kFlags) {
        if (what.find(std::string(".") + field + ":") != std::string::npos)
          throw std::invalid_argument(std::string(flag) + ": " + what);
      }
      throw;
    }
  }
};

}  // namespace g2n::cli
