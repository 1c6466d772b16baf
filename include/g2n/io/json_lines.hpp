#pragma once
// JSON Lines text (one JSON value per line, blank lines allowed): the loop every *.jsonl reader
// shares, so each error names the source and the 1-based line the same way.

#include <cstddef>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace g2n::io {

// Calls `on_line(value, line_no)` for each non-blank line of `text`, in order. A line that is not
// valid JSON throws std::runtime_error "<source_name>:<line>: malformed JSON: <parser message>";
// exceptions thrown by `on_line` pass through unchanged.
void forEachJsonLine(
    std::string_view text, const std::string& source_name,
    const std::function<void(const nlohmann::json& value, std::size_t line_no)>& on_line);

}  // namespace g2n::io
