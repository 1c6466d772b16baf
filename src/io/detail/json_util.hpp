#pragma once
// JSON reading helpers for the panoptic file readers (private to src/io): every failure names the
// file and the field path ("annotations[3].segments_info[0].id").

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io::detail {

using json = nlohmann::json;

[[noreturn]] inline void jsonFail(const std::filesystem::path& file, const std::string& field,
                                  const std::string& what) {
  throw std::runtime_error(file.string() + ": field '" + field + "' " + what);
}

inline json parseJson(const std::filesystem::path& file) {
  try {
    return json::parse(readFile(file));
  } catch (const json::parse_error& e) {
    throw std::runtime_error(file.string() + ": malformed JSON: " + e.what());
  }
}

inline const json& member(const json& j, const char* key, const std::filesystem::path& file,
                          const std::string& where) {
  const std::string field = where.empty() ? key : where + "." + key;
  if (!j.is_object() || !j.contains(key)) jsonFail(file, field, "is missing");
  return j[key];
}

inline const json& arrayMember(const json& j, const char* key, const std::filesystem::path& file,
                               const std::string& where) {
  const json& a = member(j, key, file, where);
  if (!a.is_array()) jsonFail(file, where.empty() ? key : where + "." + key, "must be an array");
  return a;
}

inline long long intValue(const json& j, const std::filesystem::path& file,
                          const std::string& field) {
  if (j.is_number_integer() || j.is_number_unsigned()) return j.get<long long>();
  if (j.is_number_float()) {
    const double d = j.get<double>();
    if (std::isfinite(d) && d == std::floor(d)) return static_cast<long long>(d);
  }
  if (j.is_string()) {  // PSG stores image ids as strings
    try {
      std::size_t pos = 0;
      const long long v = std::stoll(j.get<std::string>(), &pos);
      if (pos == j.get<std::string>().size()) return v;
    } catch (const std::exception&) {
    }
  }
  jsonFail(file, field, "must be an integer");
}

inline double numberValue(const json& j, const std::filesystem::path& file,
                          const std::string& field) {
  if (!j.is_number() || !std::isfinite(j.get<double>())) {
    jsonFail(file, field, "must be a finite number");
  }
  return j.get<double>();
}

inline std::string idString(const json& j) {
  return j.is_string() ? j.get<std::string>() : j.dump();
}

}  // namespace g2n::io::detail
