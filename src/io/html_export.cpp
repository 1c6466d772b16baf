#include "g2n/io/html_export.hpp"

#include <cstdlib>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"

namespace g2n::io {

namespace fs = std::filesystem;

namespace {

constexpr std::string_view kDataMarker = "<!--G2N_GRAPH_DATA-->";
constexpr std::string_view kFormat = "graph2nav/1";

std::string htmlAttributeEscape(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '"':
        out += "&quot;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

std::size_t arraySize(const nlohmann::json& graph, const char* key, bool required,
                      const std::string& source) {
  const auto it = graph.find(key);
  if (it == graph.end() || it->is_null()) {
    if (required) {
      throw std::runtime_error(source + ": " + key + ": missing (expected an array)");
    }
    return 0;
  }
  if (!it->is_array()) {
    throw std::runtime_error(source + ": " + key + ": expected an array, got " +
                             std::string(it->type_name()));
  }
  return it->size();
}

nlohmann::json parseChecked(std::string_view text, const std::string& source) {
  nlohmann::json graph;
  try {
    graph = nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw std::runtime_error(source + ": malformed JSON at byte " + std::to_string(e.byte) + ": " +
                             e.what());
  }
  return graph;
}

GraphSummary summarise(const nlohmann::json& graph, const std::string& source) {
  if (!graph.is_object()) {
    throw std::runtime_error(source + ": expected a JSON object at the top level, got " +
                             std::string(graph.type_name()));
  }
  const auto format = graph.find("format");
  if (format == graph.end() || !format->is_string() || format->get<std::string>() != kFormat) {
    throw std::runtime_error(source + ": format: expected \"" + std::string(kFormat) + "\", got " +
                             (format == graph.end() ? std::string("nothing") : format->dump()));
  }
  GraphSummary summary;
  summary.objects = arraySize(graph, "objects", true, source);
  summary.regions = arraySize(graph, "regions", false, source);
  summary.relations = arraySize(graph, "relations", false, source);
  return summary;
}

}  // namespace

fs::path resolveViewerDir(const std::optional<fs::path>& explicit_dir,
                          const fs::path& default_dir) {
  fs::path dir = default_dir;
  std::string from = "the source tree";
  if (explicit_dir) {
    dir = *explicit_dir;
    from = "--viewer-dir";
  } else if (const char* env = std::getenv("G2N_VIEWER_DIR"); env != nullptr && *env != '\0') {
    dir = env;
    from = "$G2N_VIEWER_DIR";
  }
  if (!fs::is_regular_file(dir / "index.html")) {
    throw std::runtime_error("viewer not built: " + (dir / "index.html").string() + " (from " +
                             from +
                             ") does not exist; build it with `cd viewer && npm ci && npm run "
                             "build` (scripts/setup.sh does this) or pass --viewer-dir");
  }
  return dir;
}

fs::path resolveGraphFile(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    const fs::path graph = path / "graph.json";
    if (!fs::is_regular_file(graph, ec)) {
      throw std::runtime_error(path.string() + ": run directory has no graph.json");
    }
    return graph;
  }
  if (!fs::is_regular_file(path, ec)) {
    throw std::runtime_error(path.string() + ": no such file");
  }
  return path;
}

GraphSummary checkGraphJson(std::string_view text, const std::string& source) {
  return summarise(parseChecked(text, source), source);
}

std::string renderStandaloneHtml(std::string_view index_html, std::string_view graph_json,
                                 const std::string& source_name) {
  const auto at = index_html.find(kDataMarker);
  if (at == std::string_view::npos) {
    throw std::runtime_error("viewer index.html has no " + std::string(kDataMarker) +
                             " marker (rebuild the viewer)");
  }
  const std::string compact = parseChecked(graph_json, source_name).dump();
  // '<' occurs only inside JSON strings, where \u003c means the same, so no "</script>" survives.
  std::string escaped;
  escaped.reserve(compact.size() + compact.size() / 64);
  for (const char c : compact) {
    if (c == '<') {
      escaped += "\\u003c";
    } else {
      escaped += c;
    }
  }
  std::string html;
  html.reserve(index_html.size() + escaped.size() + 128);
  html.append(index_html.substr(0, at));
  html += "<script type=\"application/json\" id=\"g2n-graph\" data-source=\"";
  html += htmlAttributeEscape(source_name);
  html += "\">";
  html += escaped;
  html += "</script>";
  html.append(index_html.substr(at + kDataMarker.size()));
  return html;
}

GraphSummary exportStandaloneHtml(const fs::path& graph_file, const fs::path& out_file,
                                  const fs::path& viewer_dir) {
  const std::string text = readFile(graph_file);
  const std::string source = graph_file.filename().string();
  const GraphSummary summary = checkGraphJson(text, graph_file.string());
  const std::string index_html = readFile(viewer_dir / "index.html");
  writeFileAtomic(out_file, renderStandaloneHtml(index_html, text, source));
  return summary;
}

}  // namespace g2n::io
