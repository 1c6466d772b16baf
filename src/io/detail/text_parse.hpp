#pragma once
// Small parsing helpers shared by the dataset readers (private to src/io). Every failure throws
// std::runtime_error naming the file, the line and the field.

#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

#include "g2n/core/transform.hpp"

namespace g2n::io::detail {

// Whitespace-separated tokens of one line.
std::vector<std::string> splitWs(std::string_view line);
std::string trim(std::string_view s);

// Lines of a text file with their 1-based numbers; blank lines and lines starting with '#' are
// dropped. Throws naming the file when it cannot be read.
struct TextLine {
  std::size_t number = 0;
  std::string text;
};
std::vector<TextLine> readDataLines(const std::filesystem::path& path);

// Parses a finite double; `where` is prefixed to the error ("file:line: field").
double parseDouble(const std::string& token, const std::string& where);
long long parseInt(const std::string& token, const std::string& where);

std::string at(const std::filesystem::path& file, std::size_t line);  // "file:line"

// Nearest rigid transform to a 3x3 + translation read from a file (calibration and trajectory
// files carry 6-9 significant digits, so their rotations are orthonormal only to ~1e-6).
Isometry3 orthonormalized(const Mat3& R, const Vec3& t);

// Frame number from a file stem: trailing digits ("frame000012" → 12, "00042" → 42).
// nullopt-like: returns -1 when the stem has no trailing digits.
long long trailingNumber(const std::string& stem);

// Files in `dir` whose extension (lower-case, with dot) is in `exts`, sorted by name.
std::vector<std::filesystem::path> listFiles(const std::filesystem::path& dir,
                                             const std::vector<std::string>& exts,
                                             const std::string& prefix = {});

}  // namespace g2n::io::detail
