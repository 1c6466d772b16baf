#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "g2n/io/atomic_file.hpp"
#include "g2n/io/svg.hpp"
#include "support/test_support.hpp"

namespace {

using g2n::io::SvgDocument;

TEST(Svg, RejectsBadSize) {
  EXPECT_THROW(SvgDocument(0, 10), std::invalid_argument);
  EXPECT_THROW(SvgDocument(10, -1), std::invalid_argument);
  EXPECT_THROW(SvgDocument(std::nan(""), 10), std::invalid_argument);
}

TEST(Svg, WritesElementsWithStyles) {
  SvgDocument doc(200, 100);
  doc.setBackground("white");
  doc.rect(1, 2, 30, 40, g2n::io::SvgStyle::filled("#ff0000", 0.5));
  doc.line(0, 0, 10, 10, g2n::io::SvgStyle::stroked("blue", 2, 1.0, "4 2"));
  doc.polyline({{0, 0}, {1.25, 2.5}, {3, 4}});
  doc.circle(5, 6, 7);
  doc.text(10, 20, "a < b & \"c\"", g2n::io::SvgTextStyle::sized(10, g2n::io::SvgAnchor::kMiddle));
  EXPECT_EQ(doc.elementCount(), 5u);
  const std::string s = doc.str();
  EXPECT_NE(s.find(R"(viewBox="0 0 200 100")"), std::string::npos);
  EXPECT_NE(s.find(R"(<rect x="1" y="2" width="30" height="40" fill="#ff0000" stroke="none")"),
            std::string::npos);
  EXPECT_NE(s.find(R"(opacity="0.5")"), std::string::npos);
  EXPECT_NE(s.find(R"(stroke-dasharray="4 2")"), std::string::npos);
  EXPECT_NE(s.find(R"(points="0,0 1.25,2.5 3,4")"), std::string::npos);
  EXPECT_NE(s.find(R"(<circle cx="5" cy="6" r="7")"), std::string::npos);
  EXPECT_NE(s.find("a &lt; b &amp; &quot;c&quot;</text>"), std::string::npos);
  EXPECT_NE(s.find(R"(text-anchor="middle")"), std::string::npos);
  EXPECT_EQ(s.rfind("</svg>\n"), s.size() - 7);
}

TEST(Svg, EscapesAttributeValuesAndDropsControlChars) {
  EXPECT_EQ(g2n::io::svgEscape("x\"'<>&\x01y"), "x&quot;&apos;&lt;&gt;&amp;y");
  EXPECT_EQ(g2n::io::svgEscape("café ✓"), "café ✓");
}

TEST(Svg, FrameMapsDataUpToSvgDown) {
  SvgDocument::Frame f(0, 0, 10, 5, 10, 10, 100, 100, /*equal_aspect=*/true);
  EXPECT_DOUBLE_EQ(f.scaleX(), 10.0);
  EXPECT_DOUBLE_EQ(f.scaleY(), 10.0);
  EXPECT_DOUBLE_EQ(f.x(0), 10.0);
  EXPECT_DOUBLE_EQ(f.x(10), 110.0);
  // 50 px of data height centred in the 100 px box: y=0 maps to 85, y=5 to 35.
  EXPECT_DOUBLE_EQ(f.y(0), 85.0);
  EXPECT_DOUBLE_EQ(f.y(5), 35.0);
  SvgDocument::Frame g(0, 0, 10, 5, 0, 0, 100, 100, /*equal_aspect=*/false);
  EXPECT_DOUBLE_EQ(g.y(5), 0.0);
  EXPECT_DOUBLE_EQ(g.y(0), 100.0);
}

TEST(Svg, SavesAtomically) {
  g2n::test::TempDir dir;
  SvgDocument doc(10, 10);
  doc.circle(5, 5, 2);
  const auto path = dir.path() / "sub" / "pic.svg";
  doc.save(path);
  EXPECT_EQ(g2n::io::readFile(path), doc.str());
  // Nothing but the target is left behind.
  std::size_t n = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir.path() / "sub")) {
    (void)e;
    ++n;
  }
  EXPECT_EQ(n, 1u);
}

}  // namespace
