#pragma once
// The web viewer's files as the CLI sees them: where the built viewer is, a first check that a
// file is graph2nav/1 JSON, and the self-contained HTML export (viewer page with the graph inlined,
// opens offline from file://).

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

namespace g2n::io {

// The built viewer folder (holding index.html): `explicit_dir` when given, else $G2N_VIEWER_DIR
// when set, else `default_dir`. Throws std::runtime_error saying how to build the viewer when
// index.html is not there.
std::filesystem::path resolveViewerDir(const std::optional<std::filesystem::path>& explicit_dir,
                                       const std::filesystem::path& default_dir);

// `path` itself, or path/graph.json when `path` is a run directory. Throws std::runtime_error
// naming the path when there is no such file.
std::filesystem::path resolveGraphFile(const std::filesystem::path& path);

struct GraphSummary {
  std::size_t objects = 0;
  std::size_t regions = 0;
  std::size_t relations = 0;
};

// Checks that `text` is JSON with "format": "graph2nav/1" and arrays where the format has them
// (objects; regions and relations when present). Throws std::runtime_error naming `source` and
// the field (or the byte offset of a JSON syntax error). The viewer checks every field again.
GraphSummary checkGraphJson(std::string_view text, const std::string& source);

// The viewer page with `graph_json` inlined where index.html holds <!--G2N_GRAPH_DATA-->.
// `graph_json` must already be checked; it is re-serialised compactly and escaped for a script
// element. `source_name` is shown in the page. Throws std::runtime_error when the marker is
// missing.
std::string renderStandaloneHtml(std::string_view index_html, std::string_view graph_json,
                                 const std::string& source_name);

// Reads and checks `graph_file`, writes the self-contained page to `out_file` atomically.
GraphSummary exportStandaloneHtml(const std::filesystem::path& graph_file,
                                  const std::filesystem::path& out_file,
                                  const std::filesystem::path& viewer_dir);

}  // namespace g2n::io
