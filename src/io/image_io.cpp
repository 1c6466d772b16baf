#include "g2n/io/image_io.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

namespace fs = std::filesystem;

namespace {

cv::Mat readOrThrow(const fs::path& path, int flags, const char* what) {
  if (!fs::exists(path))
    throw std::runtime_error(path.string() + ": file not found (" + what + ")");
  cv::Mat m = cv::imread(path.string(), flags);
  if (m.empty()) {
    throw std::runtime_error(path.string() + ": cannot decode image (" + what +
                             "): corrupt or unsupported file");
  }
  return m;
}

void writeOrThrow(const fs::path& path, const cv::Mat& m) {
  writeViaTempFile(path, [&](const fs::path& tmp) {
    if (!cv::imwrite(tmp.string(), m))
      throw std::runtime_error(path.string() + ": cannot write image");
  });
}

}  // namespace

RgbImage readRgbImage(const fs::path& path) {
  cv::Mat bgr = readOrThrow(path, cv::IMREAD_COLOR, "RGB image");
  RgbImage out(bgr.cols, bgr.rows);
  for (int v = 0; v < bgr.rows; ++v) {
    const auto* row = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < bgr.cols; ++u) out(u, v) = Rgb8{row[u][2], row[u][1], row[u][0]};
  }
  return out;
}

void writeRgbPng(const fs::path& path, const RgbImage& rgb) {
  cv::Mat bgr(rgb.height(), rgb.width(), CV_8UC3);
  for (int v = 0; v < rgb.height(); ++v) {
    auto* row = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < rgb.width(); ++u) {
      const Rgb8 c = rgb(u, v);
      row[u] = cv::Vec3b(c.b, c.g, c.r);
    }
  }
  writeOrThrow(path, bgr);
}

DepthImage readDepthPng16(const fs::path& path, double depth_scale) {
  if (!(depth_scale > 0.0) || !std::isfinite(depth_scale)) {
    throw std::invalid_argument(path.string() + ": depth_scale must be finite and > 0");
  }
  cv::Mat raw = readOrThrow(path, cv::IMREAD_ANYDEPTH | cv::IMREAD_GRAYSCALE, "16-bit depth");
  if (raw.type() != CV_16UC1) {
    throw std::runtime_error(path.string() + ": depth image must be single-channel 16-bit, got " +
                             std::to_string(raw.channels()) + " channel(s), depth code " +
                             std::to_string(raw.depth()));
  }
  DepthImage out(raw.cols, raw.rows, 0.0f);
  const float inv = static_cast<float>(1.0 / depth_scale);
  for (int v = 0; v < raw.rows; ++v) {
    const auto* row = raw.ptr<std::uint16_t>(v);
    for (int u = 0; u < raw.cols; ++u) out(u, v) = static_cast<float>(row[u]) * inv;
  }
  return out;
}

void writeDepthPng16(const fs::path& path, const DepthImage& depth_m, double depth_scale) {
  cv::Mat raw(depth_m.height(), depth_m.width(), CV_16UC1);
  for (int v = 0; v < depth_m.height(); ++v) {
    auto* row = raw.ptr<std::uint16_t>(v);
    for (int u = 0; u < depth_m.width(); ++u) {
      const double d = depth_m(u, v);
      const double q = (std::isfinite(d) && d > 0.0) ? std::round(d * depth_scale) : 0.0;
      row[u] = static_cast<std::uint16_t>(std::clamp(q, 0.0, 65535.0));
    }
  }
  writeOrThrow(path, raw);
}

SegmentIdImage readPanopticPng(const fs::path& path) {
  cv::Mat bgr = readOrThrow(path, cv::IMREAD_UNCHANGED, "panoptic PNG");
  if (bgr.depth() != CV_8U || (bgr.channels() != 3 && bgr.channels() != 4)) {
    throw std::runtime_error(path.string() +
                             ": panoptic PNG must be 8-bit RGB (id = R + 256 G + 256^2 B)");
  }
  SegmentIdImage out(bgr.cols, bgr.rows, 0);
  const int ch = bgr.channels();
  for (int v = 0; v < bgr.rows; ++v) {
    const auto* row = bgr.ptr<std::uint8_t>(v);
    for (int u = 0; u < bgr.cols; ++u) {
      const std::uint8_t* px = row + static_cast<std::ptrdiff_t>(u) * ch;  // OpenCV order: B G R
      out(u, v) = static_cast<std::uint32_t>(px[2]) + 256u * px[1] + 65536u * px[0];
    }
  }
  return out;
}

void writePanopticPng(const fs::path& path, const SegmentIdImage& ids) {
  cv::Mat bgr(ids.height(), ids.width(), CV_8UC3);
  for (int v = 0; v < ids.height(); ++v) {
    auto* row = bgr.ptr<cv::Vec3b>(v);
    for (int u = 0; u < ids.width(); ++u) {
      const std::uint32_t id = ids(u, v);
      if (id >= (1u << 24)) {
        throw std::invalid_argument(path.string() + ": segment id " + std::to_string(id) +
                                    " does not fit in 24-bit RGB");
      }
      row[u] = cv::Vec3b(static_cast<std::uint8_t>((id >> 16) & 0xff),
                         static_cast<std::uint8_t>((id >> 8) & 0xff),
                         static_cast<std::uint8_t>(id & 0xff));
    }
  }
  writeOrThrow(path, bgr);
}

}  // namespace g2n::io
