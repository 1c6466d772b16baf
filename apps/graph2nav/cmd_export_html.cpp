// `graph2nav export-html graph.json -o graph.html`: one self-contained page (viewer script and
// graph inlined) that opens offline from disk.
#include <cstdio>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "command.hpp"
#include "g2n/io/html_export.hpp"

namespace {

namespace fs = std::filesystem;

struct ExportHtmlOptions {
  std::string input;
  std::string output;
  std::string viewer_dir;
};

int runExportHtml(const ExportHtmlOptions& opts) {
  const fs::path graph_file = g2n::io::resolveGraphFile(opts.input);
  std::optional<fs::path> viewer_flag;
  if (!opts.viewer_dir.empty()) viewer_flag = fs::path(opts.viewer_dir);
  const fs::path viewer_dir =
      g2n::io::resolveViewerDir(viewer_flag, fs::path(G2N_SOURCE_DIR) / "viewer" / "dist");
  const fs::path out = opts.output;
  const auto summary = g2n::io::exportStandaloneHtml(graph_file, out, viewer_dir);
  std::error_code ec;
  const auto bytes = fs::file_size(out, ec);
  std::printf(
      "graph2nav export-html: wrote %s (%.0f KiB; %zu objects, %zu regions, %zu relations)\n",
      out.string().c_str(), ec ? 0.0 : static_cast<double>(bytes) / 1024.0, summary.objects,
      summary.regions, summary.relations);
  return g2n::cli::kExitOk;
}

const bool registered = g2n::cli::registerCommand(
    "export-html", "Write a self-contained HTML page showing a scene graph (opens offline)",
    [](CLI::App& sub) {
      auto opts = std::make_shared<ExportHtmlOptions>();
      sub.add_option("input", opts->input, "graph2nav/1 file or run directory")->required();
      sub.add_option("-o,--output", opts->output, "HTML file to write")->required();
      sub.add_option("--viewer-dir", opts->viewer_dir,
                     "Built viewer folder (default: $G2N_VIEWER_DIR, else viewer/dist)");
      return [opts] { return runExportHtml(*opts); };
    });

}  // namespace
