#pragma once
// A small SVG builder for report pictures (search paths, bar charts, maps). Coordinates are in
// user units of the document's view box; y grows downwards as in SVG. Callers map their own frames
// (e.g. world metres, y up) onto it, see SvgDocument::Frame.

#include <filesystem>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace g2n::io {

struct SvgStyle {
  std::string fill = "none";  // any SVG colour: "#1f77b4", "red", "none"
  std::string stroke = "black";
  double stroke_width = 1.0;
  double opacity = 1.0;  // applied to fill and stroke
  std::string dash;      // stroke-dasharray, e.g. "4 2"; empty = solid

  // Shorthands (designated initializers that skip members warn under -Wextra).
  static SvgStyle filled(std::string colour, double opacity = 1.0) {
    SvgStyle s;
    s.fill = std::move(colour);
    s.stroke = "none";
    s.stroke_width = 0.0;
    s.opacity = opacity;
    return s;
  }
  static SvgStyle stroked(std::string colour, double width = 1.0, double opacity = 1.0,
                          std::string dash = {}) {
    SvgStyle s;
    s.stroke = std::move(colour);
    s.stroke_width = width;
    s.opacity = opacity;
    s.dash = std::move(dash);
    return s;
  }
};

enum class SvgAnchor { kStart, kMiddle, kEnd };

struct SvgTextStyle {
  double size = 12.0;
  std::string fill = "black";
  SvgAnchor anchor = SvgAnchor::kStart;
  bool bold = false;
  double rotate_deg = 0.0;  // about the text's anchor point
  std::string font_family = "sans-serif";

  static SvgTextStyle sized(double size, SvgAnchor anchor = SvgAnchor::kStart,
                            std::string fill = "black") {
    SvgTextStyle t;
    t.size = size;
    t.anchor = anchor;
    t.fill = std::move(fill);
    return t;
  }
};

class SvgDocument {
 public:
  // A document of width × height user units (rendered at that many pixels). Throws
  // std::invalid_argument when a size is not positive and finite.
  SvgDocument(double width, double height);

  double width() const { return width_; }
  double height() const { return height_; }

  void setBackground(std::string colour) { background_ = std::move(colour); }
  void rect(double x, double y, double w, double h, const SvgStyle& style = {});
  void line(double x1, double y1, double x2, double y2, const SvgStyle& style = {});
  void polyline(const std::vector<std::pair<double, double>>& points, const SvgStyle& style = {});
  void polygon(const std::vector<std::pair<double, double>>& points, const SvgStyle& style = {});
  void circle(double cx, double cy, double r, const SvgStyle& style = {});
  // `content` is escaped (&, <, >, quotes); any UTF-8 is kept.
  void text(double x, double y, std::string_view content, const SvgTextStyle& style = {});
  // A <title> tooltip for the whole document (escaped).
  void setTitle(std::string_view title);

  std::size_t elementCount() const { return elements_.size(); }
  std::string str() const;
  // Writes the document atomically (temp file + rename); throws std::runtime_error naming the path.
  void save(const std::filesystem::path& path) const;

  // Maps a rectangle of data coordinates (x right, y up: metres, seconds, …) onto a pixel box of
  // the document, keeping the aspect ratio when `equal_aspect` is set (maps) and stretching
  // otherwise (charts).
  class Frame {
   public:
    Frame(double data_min_x, double data_min_y, double data_max_x, double data_max_y,
          double px_left, double px_top, double px_width, double px_height, bool equal_aspect);
    double x(double data_x) const { return off_x_ + (data_x - min_x_) * sx_; }
    double y(double data_y) const { return off_y_ - (data_y - min_y_) * sy_; }
    std::pair<double, double> operator()(double data_x, double data_y) const {
      return {x(data_x), y(data_y)};
    }
    double scaleX() const { return sx_; }
    double scaleY() const { return sy_; }

   private:
    double min_x_, min_y_, sx_, sy_, off_x_, off_y_;
  };

 private:
  double width_;
  double height_;
  std::string background_;
  std::string title_;
  std::vector<std::string> elements_;
};

// XML-escapes text for element content and attribute values.
std::string svgEscape(std::string_view s);

}  // namespace g2n::io
