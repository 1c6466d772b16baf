// `graph2nav view` and `graph2nav export-html` on good and bad input. A stand-in viewer page
// (index.html with the data marker) keeps these independent of the npm build; the browser tests
// (tests/viewer) run the real page.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/html_export.hpp"
#include "g2n/io/live_view_server.hpp"
#include "support/test_support.hpp"

namespace g2n {
namespace {

namespace fs = std::filesystem;

constexpr const char* kGraph = R"({"format": "graph2nav/1",
  "site": {"id": "site", "name": "lab", "regions": [1]},
  "regions": [{"id": 1, "kind": "room", "name": "office", "objects": [3, 4]}],
  "objects": [
    {"id": 3, "name": "chair_3", "class": "chair", "class_id": 56, "centroid": [1, 1, 0.4],
     "aabb": {"min": [0.8, 0.8, 0], "max": [1.2, 1.2, 0.8]}, "region": 1},
    {"id": 4, "name": "table_4", "class": "table", "class_id": 60, "centroid": [2, 1, 0.4],
     "aabb": {"min": [1.5, 0.6, 0], "max": [2.5, 1.4, 0.75]}, "region": 1}],
  "relations": [{"subject": 3, "predicate": "beside", "object": 4, "confidence": 0.8}]})";

constexpr const char* kIndex =
    "<!doctype html><html><body><!--G2N_GRAPH_DATA--><script>/*viewer*/</script></body></html>";

struct ViewFixture : ::testing::Test {
  test::TempDir tmp;
  fs::path viewer = tmp / "viewer";
  fs::path graph = tmp / "graph.json";
  void SetUp() override {
    fs::create_directories(viewer);
    test::writeText(viewer / "index.html", kIndex);
    test::writeText(graph, kGraph);
  }
  std::string viewerFlag() const { return " --viewer-dir '" + viewer.string() + "'"; }
};

bool has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
}

TEST_F(ViewFixture, ViewServesOnLoopbackAndPrintsTheUrl) {
  const auto r =
      test::runCli("view '" + graph.string() + "' --port 0 --exit-after 0.3" + viewerFlag());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(has(r.stdout_text, "(2 objects, 1 regions, 1 relations) at http://127.0.0.1:"))
      << r.stdout_text;
  EXPECT_TRUE(has(r.stdout_text, "stopped after")) << r.stdout_text;
}

TEST_F(ViewFixture, ViewTakesARunDirectory) {
  const auto r =
      test::runCli("view '" + tmp.path().string() + "' --port 0 --exit-after 0.2" + viewerFlag());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(has(r.stdout_text, "graph.json (2 objects")) << r.stdout_text;
}

TEST_F(ViewFixture, ViewMissingFileOrRunDirWithoutGraph) {
  auto r = test::runCli("view '" + (tmp / "nope.json").string() + "'" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "nope.json: no such file")) << r.stderr_text;
  r = test::runCli("view '" + viewer.string() + "'" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "run directory has no graph.json")) << r.stderr_text;
}

TEST_F(ViewFixture, ViewMalformedJsonNamesFileAndByte) {
  const std::string text = kGraph;
  test::writeText(graph, text.substr(0, text.size() / 2));
  const auto r = test::runCli("view '" + graph.string() + "' --port 0" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "graph.json: malformed JSON at byte")) << r.stderr_text;
}

TEST_F(ViewFixture, ViewWrongFormatOrMissingObjects) {
  test::writeText(graph, R"({"format": "spark_dsg", "objects": []})");
  auto r = test::runCli("view '" + graph.string() + "' --port 0" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "format: expected \"graph2nav/1\", got \"spark_dsg\""))
      << r.stderr_text;
  test::writeText(graph, R"({"format": "graph2nav/1", "objects": {}})");
  r = test::runCli("view '" + graph.string() + "' --port 0" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "objects: expected an array")) << r.stderr_text;
}

TEST_F(ViewFixture, ViewBadPortIsAUsageError) {
  for (const char* port : {"70000", "-1", "http"}) {
    const auto r = test::runCli("view '" + graph.string() + "' --port " + port + viewerFlag());
    EXPECT_EQ(r.exit_code, 2) << port;
    EXPECT_TRUE(has(r.stderr_text, "--port")) << port << ": " << r.stderr_text;
  }
  const auto r = test::runCli("view '" + graph.string() + "' --exit-after -3" + viewerFlag());
  EXPECT_EQ(r.exit_code, 2);
}

TEST_F(ViewFixture, ViewPortInUseSaysSo) {
  io::LiveViewConfig config;
  config.port = 0;
  config.viewer_dir = viewer;
  io::LiveViewServer busy(config);
  busy.start();
  const auto r = test::runCli("view '" + graph.string() + "' --port " +
                              std::to_string(busy.port()) + " --exit-after 5" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "cannot listen on 127.0.0.1:" + std::to_string(busy.port())))
      << r.stderr_text;
}

TEST_F(ViewFixture, ViewerNotBuiltIsAClearError) {
  const auto r = test::runCli("view '" + graph.string() + "' --viewer-dir '" +
                              (tmp / "no-viewer").string() + "'");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "viewer not built")) << r.stderr_text;
  EXPECT_TRUE(has(r.stderr_text, "npm run build")) << r.stderr_text;
}

TEST_F(ViewFixture, ExportHtmlInlinesTheGraph) {
  const fs::path out = tmp / "out" / "graph.html";
  const auto r =
      test::runCli("export-html '" + graph.string() + "' -o '" + out.string() + "'" + viewerFlag());
  ASSERT_EQ(r.exit_code, 0) << r.stderr_text;
  EXPECT_TRUE(has(r.stdout_text, "2 objects, 1 regions, 1 relations")) << r.stdout_text;
  const std::string html = io::readFile(out);
  const std::string open =
      R"(<script type="application/json" id="g2n-graph" data-source="graph.json">)";
  const auto at = html.find(open);
  ASSERT_NE(at, std::string::npos) << html;
  EXPECT_FALSE(has(html, "<!--G2N_GRAPH_DATA-->"));
  const auto end = html.find("</script>", at);
  const auto inlined = nlohmann::json::parse(html.substr(at + open.size(), end - at - open.size()));
  EXPECT_EQ(inlined, nlohmann::json::parse(kGraph));
  EXPECT_TRUE(has(html, "<script>/*viewer*/</script>"));
}

TEST_F(ViewFixture, ExportHtmlBadInputWritesNothing) {
  const fs::path out = tmp / "graph.html";
  test::writeText(graph, "{\"format\": \"graph2nav/1\", \"objects\": [");
  auto r =
      test::runCli("export-html '" + graph.string() + "' -o '" + out.string() + "'" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "malformed JSON")) << r.stderr_text;
  EXPECT_FALSE(fs::exists(out));
  r = test::runCli("export-html '" + graph.string() + "'" + viewerFlag());
  EXPECT_EQ(r.exit_code, 2) << "-o is required";
  test::writeText(graph, kGraph);
  test::writeText(viewer / "index.html", "<html>no marker</html>");
  r = test::runCli("export-html '" + graph.string() + "' -o '" + out.string() + "'" + viewerFlag());
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(has(r.stderr_text, "marker")) << r.stderr_text;
  EXPECT_FALSE(fs::exists(out));
}

TEST(HtmlExport, ScriptLikeTextCannotCloseTheDataElement) {
  const std::string graph =
      R"({"format":"graph2nav/1","objects":[{"id":1,"class":"x","name":"</script><b>"}]})";
  const std::string html = io::renderStandaloneHtml("<!--G2N_GRAPH_DATA-->", graph, "a\"<b>.json");
  EXPECT_EQ(html.find("</script><b>"), std::string::npos) << html;
  EXPECT_NE(html.find(R"(\u003c/script>\u003cb>)"), std::string::npos) << html;
  EXPECT_NE(html.find(R"(data-source="a&quot;&lt;b&gt;.json")"), std::string::npos) << html;
  // What the page parses is the original graph.
  const auto open = html.find('>') + 1;
  const auto close = html.rfind("</script>");
  EXPECT_EQ(nlohmann::json::parse(html.substr(open, close - open)), nlohmann::json::parse(graph));
}

TEST(HtmlExport, CheckGraphJsonCountsAndRejects) {
  const auto s = io::checkGraphJson(kGraph, "g.json");
  EXPECT_EQ(s.objects, 2u);
  EXPECT_EQ(s.regions, 1u);
  EXPECT_EQ(s.relations, 1u);
  EXPECT_THROW(io::checkGraphJson("[]", "g.json"), std::runtime_error);
  EXPECT_THROW(io::checkGraphJson(R"({"format":"graph2nav/1"})", "g.json"), std::runtime_error);
  EXPECT_THROW(io::checkGraphJson(R"({"format":"graph2nav/1","objects":[],"relations":3})", "g"),
               std::runtime_error);
}

}  // namespace
}  // namespace g2n
