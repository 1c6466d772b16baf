#include "text_parse.hpp"

#include <Eigen/SVD>
#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <stdexcept>

namespace g2n::io::detail {

namespace fs = std::filesystem;

std::vector<std::string> splitWs(std::string_view line) {
  std::vector<std::string> out;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && std::isspace(static_cast<unsigned char>(line[i]))) ++i;
    std::size_t j = i;
    while (j < line.size() && !std::isspace(static_cast<unsigned char>(line[j]))) ++j;
    if (j > i) out.emplace_back(line.substr(i, j - i));
    i = j;
  }
  return out;
}

std::string trim(std::string_view s) {
  std::size_t b = 0, e = s.size();
  while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
  while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
  return std::string(s.substr(b, e - b));
}

std::vector<TextLine> readDataLines(const fs::path& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path.string() + ": cannot open file");
  std::vector<TextLine> lines;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    ++n;
    std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    lines.push_back({n, std::move(t)});
  }
  if (in.bad()) throw std::runtime_error(path.string() + ": read error");
  return lines;
}

double parseDouble(const std::string& token, const std::string& where) {
  double v = 0.0;
  const char* b = token.data();
  const char* e = b + token.size();
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e || !std::isfinite(v)) {
    throw std::runtime_error(where + ": expected a finite number, got '" + token + "'");
  }
  return v;
}

long long parseInt(const std::string& token, const std::string& where) {
  long long v = 0;
  const char* b = token.data();
  const char* e = b + token.size();
  auto [ptr, ec] = std::from_chars(b, e, v);
  if (ec != std::errc() || ptr != e) {
    throw std::runtime_error(where + ": expected an integer, got '" + token + "'");
  }
  return v;
}

std::string at(const fs::path& file, std::size_t line) {
  return file.string() + ":" + std::to_string(line);
}

Isometry3 orthonormalized(const Mat3& R, const Vec3& t) {
  Eigen::JacobiSVD<Mat3> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  Mat3 Rn = svd.matrixU() * svd.matrixV().transpose();
  if (Rn.determinant() < 0) {
    Mat3 U = svd.matrixU();
    U.col(2) *= -1.0;
    Rn = U * svd.matrixV().transpose();
  }
  Isometry3 T = Isometry3::Identity();
  T.linear() = Rn;
  T.translation() = t;
  return T;
}

long long trailingNumber(const std::string& stem) {
  std::size_t e = stem.size();
  std::size_t b = e;
  while (b > 0 && std::isdigit(static_cast<unsigned char>(stem[b - 1]))) --b;
  if (b == e || e - b > 18) return -1;
  return std::stoll(stem.substr(b));
}

std::vector<fs::path> listFiles(const fs::path& dir, const std::vector<std::string>& exts,
                                const std::string& prefix) {
  std::vector<fs::path> out;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return out;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(),
                   [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (std::find(exts.begin(), exts.end(), ext) == exts.end()) continue;
    if (!prefix.empty() && entry.path().filename().string().rfind(prefix, 0) != 0) continue;
    out.push_back(entry.path());
  }
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace g2n::io::detail
