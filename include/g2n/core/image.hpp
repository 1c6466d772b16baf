#pragma once
// A plain row-major image, so the core needs no imaging library. Adapters in io convert to and
// from OpenCV.

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace g2n {

struct Rgb8 {
  std::uint8_t r = 0, g = 0, b = 0;
  friend bool operator==(const Rgb8&, const Rgb8&) = default;
};

template <typename T>
class Image {
 public:
  Image() = default;
  Image(int width, int height, T fill = T{})
      : width_(width), height_(height), data_(checkedSize(width, height), fill) {}

  int width() const { return width_; }
  int height() const { return height_; }
  bool empty() const { return data_.empty(); }
  std::size_t size() const { return data_.size(); }
  bool contains(int u, int v) const { return u >= 0 && v >= 0 && u < width_ && v < height_; }
  bool sameSize(int width, int height) const { return width_ == width && height_ == height; }
  template <typename U>
  bool sameSize(const Image<U>& o) const { return width_ == o.width() && height_ == o.height(); }

  T& operator()(int u, int v) { return data_[index(u, v)]; }
  const T& operator()(int u, int v) const { return data_[index(u, v)]; }
  T* data() { return data_.data(); }
  const T* data() const { return data_.data(); }
  std::vector<T>& pixels() { return data_; }
  const std::vector<T>& pixels() const { return data_; }

  friend bool operator==(const Image&, const Image&) = default;

 private:
  static std::size_t checkedSize(int width, int height) {
    if (width < 0 || height < 0) {
      throw std::invalid_argument("Image: negative size " + std::to_string(width) + "x" +
                                  std::to_string(height));
    }
    return static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  }
  std::size_t index(int u, int v) const {
    return static_cast<std::size_t>(v) * static_cast<std::size_t>(width_) +
           static_cast<std::size_t>(u);
  }

  int width_ = 0;
  int height_ = 0;
  std::vector<T> data_;
};

using DepthImage = Image<float>;              // metres; 0 or non-finite = no measurement
using SegmentIdImage = Image<std::uint32_t>;  // panoptic segment id per pixel; 0 = void
using RgbImage = Image<Rgb8>;

}  // namespace g2n
