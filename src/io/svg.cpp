#include "g2n/io/svg.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

namespace {

// Numbers with at most 3 decimals, no trailing zeros: keeps files small and diffs stable.
std::string num(double v) {
  if (!std::isfinite(v)) v = 0.0;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  std::string s = buf;
  while (!s.empty() && s.back() == '0') s.pop_back();
  if (!s.empty() && s.back() == '.') s.pop_back();
  if (s == "-0") s = "0";
  return s;
}

// ` name="value"` with the value escaped.
std::string attr(std::string_view name, std::string_view value) {
  std::string out = " ";
  out += name;
  out += "=\"";
  out += svgEscape(value);
  out += '"';
  return out;
}
std::string attr(std::string_view name, double value) { return attr(name, num(value)); }

std::string styleAttrs(const SvgStyle& st) {
  std::string out =
      attr("fill", st.fill) + attr("stroke", st.stroke) + attr("stroke-width", st.stroke_width);
  if (st.opacity < 1.0) out += attr("opacity", std::clamp(st.opacity, 0.0, 1.0));
  if (!st.dash.empty()) out += attr("stroke-dasharray", st.dash);
  return out;
}

std::string pointList(const std::vector<std::pair<double, double>>& points) {
  std::string out;
  for (const auto& [x, y] : points) {
    if (!out.empty()) out += ' ';
    out += num(x) + "," + num(y);
  }
  return out;
}

}  // namespace

std::string svgEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '\'':
        out += "&apos;";
        break;
      default:
        // Control characters other than tab/newline are not allowed in XML 1.0.
        if (static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\n') break;
        out += c;
    }
  }
  return out;
}

SvgDocument::SvgDocument(double width, double height) : width_(width), height_(height) {
  if (!(std::isfinite(width) && width > 0) || !(std::isfinite(height) && height > 0)) {
    throw std::invalid_argument("SvgDocument: width and height must be positive, got " +
                                num(width) + " x " + num(height));
  }
}

void SvgDocument::rect(double x, double y, double w, double h, const SvgStyle& style) {
  elements_.push_back("<rect" + attr("x", x) + attr("y", y) + attr("width", std::max(0.0, w)) +
                      attr("height", std::max(0.0, h)) + styleAttrs(style) + "/>");
}

void SvgDocument::line(double x1, double y1, double x2, double y2, const SvgStyle& style) {
  elements_.push_back("<line" + attr("x1", x1) + attr("y1", y1) + attr("x2", x2) + attr("y2", y2) +
                      styleAttrs(style) + "/>");
}

void SvgDocument::polyline(const std::vector<std::pair<double, double>>& points,
                           const SvgStyle& style) {
  if (points.empty()) return;
  elements_.push_back("<polyline" + attr("points", pointList(points)) + styleAttrs(style) + "/>");
}

void SvgDocument::polygon(const std::vector<std::pair<double, double>>& points,
                          const SvgStyle& style) {
  if (points.empty()) return;
  elements_.push_back("<polygon" + attr("points", pointList(points)) + styleAttrs(style) + "/>");
}

void SvgDocument::circle(double cx, double cy, double r, const SvgStyle& style) {
  elements_.push_back("<circle" + attr("cx", cx) + attr("cy", cy) + attr("r", std::max(0.0, r)) +
                      styleAttrs(style) + "/>");
}

void SvgDocument::text(double x, double y, std::string_view content, const SvgTextStyle& style) {
  const char* anchor = style.anchor == SvgAnchor::kMiddle ? "middle"
                       : style.anchor == SvgAnchor::kEnd  ? "end"
                                                          : "start";
  std::string e = "<text" + attr("x", x) + attr("y", y) + attr("font-size", style.size) +
                  attr("font-family", style.font_family) + attr("fill", style.fill) +
                  attr("text-anchor", anchor);
  if (style.bold) e += attr("font-weight", "bold");
  if (style.rotate_deg != 0.0) {
    e += attr("transform", "rotate(" + num(style.rotate_deg) + " " + num(x) + " " + num(y) + ")");
  }
  e += ">";
  e += svgEscape(content);
  e += "</text>";
  elements_.push_back(std::move(e));
}

void SvgDocument::setTitle(std::string_view title) { title_ = svgEscape(title); }

std::string SvgDocument::str() const {
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\"" + attr("width", width_) +
         attr("height", height_) + attr("viewBox", "0 0 " + num(width_) + " " + num(height_)) +
         ">\n";
  if (!title_.empty()) out += "<title>" + title_ + "</title>\n";
  if (!background_.empty()) {
    out += "<rect x=\"0\" y=\"0\"" + attr("width", width_) + attr("height", height_) +
           attr("fill", background_) + "/>\n";
  }
  for (const auto& e : elements_) {
    out += e;
    out += '\n';
  }
  out += "</svg>\n";
  return out;
}

void SvgDocument::save(const std::filesystem::path& path) const { writeFileAtomic(path, str()); }

SvgDocument::Frame::Frame(double data_min_x, double data_min_y, double data_max_x,
                          double data_max_y, double px_left, double px_top, double px_width,
                          double px_height, bool equal_aspect)
    : min_x_(data_min_x), min_y_(data_min_y) {
  double dx = data_max_x - data_min_x;
  double dy = data_max_y - data_min_y;
  if (!(dx > 0) || !std::isfinite(dx)) dx = 1.0;
  if (!(dy > 0) || !std::isfinite(dy)) dy = 1.0;
  sx_ = px_width / dx;
  sy_ = px_height / dy;
  double used_w = px_width, used_h = px_height;
  if (equal_aspect) {
    const double s = std::min(sx_, sy_);
    sx_ = sy_ = s;
    used_w = dx * s;
    used_h = dy * s;
  }
  // Centre the used box in the pixel box; y is flipped (data up = SVG down).
  off_x_ = px_left + 0.5 * (px_width - used_w);
  off_y_ = px_top + 0.5 * (px_height - used_h) + used_h;
}

}  // namespace g2n::io
