#include "g2n/io/json_lines.hpp"

#include <stdexcept>

namespace g2n::io {

void forEachJsonLine(
    std::string_view text, const std::string& source_name,
    const std::function<void(const nlohmann::json& value, std::size_t line_no)>& on_line) {
  std::size_t line_no = 0;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string_view::npos) end = text.size();
    const std::string_view line = text.substr(begin, end - begin);
    begin = end + 1;
    ++line_no;
    if (line.find_first_not_of(" \t\r") == std::string_view::npos) continue;
    nlohmann::json value;
    try {
      value = nlohmann::json::parse(line);
    } catch (const nlohmann::json::parse_error& e) {
      throw std::runtime_error(source_name + ":" + std::to_string(line_no) +
                               ": malformed JSON: " + e.what());
    }
    on_line(value, line_no);
  }
}

}  // namespace g2n::io
