#pragma once
// Image files through OpenCV, with errors that name the file.

#include <filesystem>

#include "g2n/core/image.hpp"

namespace g2n::io {

RgbImage readRgbImage(const std::filesystem::path& path);       // PNG/JPEG, any depth → 8-bit RGB
void writeRgbPng(const std::filesystem::path& path, const RgbImage& rgb);  // atomic

// 16-bit single-channel depth; metres = value / depth_scale. 0 → 0 (no measurement).
DepthImage readDepthPng16(const std::filesystem::path& path, double depth_scale);
// Writes metres * depth_scale rounded, clamped to [0, 65535]; non-finite / <= 0 → 0. Atomic.
void writeDepthPng16(const std::filesystem::path& path, const DepthImage& depth_m, double depth_scale);

// Panoptic id images: 8-bit RGB PNG, id = R + 256 G + 256^2 B (COCO panoptic / PSG).
SegmentIdImage readPanopticPng(const std::filesystem::path& path);
void writePanopticPng(const std::filesystem::path& path, const SegmentIdImage& ids);  // atomic

}  // namespace g2n::io
