// Class-size priors: the compiled-in table, the YAML reader and its errors.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "g2n/core/label_space.hpp"
#include "g2n/graph/class_sizes.hpp"

namespace g2n {
namespace {

std::string readSourceFile(const std::string& rel) {
  std::ifstream in(std::filesystem::path(G2N_SOURCE_DIR) / rel);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(ClassSizes, DefaultsAreTheShippedFileWithSources) {
  const auto& t = ClassSizeTable::defaults();
  const auto car = t.find("car");
  ASSERT_TRUE(car.has_value());
  EXPECT_DOUBLE_EQ(car->length_m, 3.88);  // KITTI mean car
  EXPECT_DOUBLE_EQ(car->width_m, 1.63);
  EXPECT_DOUBLE_EQ(car->height_m, 1.53);
  EXPECT_NE(car->source.find("KITTI"), std::string::npos);
  EXPECT_FALSE(t.find("chair").has_value());
  for (const auto& [name, p] : t.entries()) EXPECT_FALSE(p.source.empty()) << name;
  EXPECT_NO_THROW(t.requireKnownClasses(LabelSpace::psg(), "defaults"));
  // Compiled in from config/graph/class_sizes.yaml: the file parses to the same table.
  const auto file = ClassSizeTable::fromYaml(readSourceFile("config/graph/class_sizes.yaml"),
                                             "config/graph/class_sizes.yaml");
  ASSERT_EQ(file.entries().size(), t.entries().size());
  for (const auto& [name, p] : file.entries()) {
    const auto d = t.find(name);
    ASSERT_TRUE(d.has_value()) << name;
    EXPECT_EQ(d->length_m, p.length_m);
    EXPECT_EQ(d->width_m, p.width_m);
    EXPECT_EQ(d->height_m, p.height_m);
  }
}

void expectError(const std::string& yaml, const std::vector<std::string>& parts) {
  try {
    ClassSizeTable::fromYaml(yaml, "sizes.yaml");
    ADD_FAILURE() << "accepted:\n" << yaml;
  } catch (const std::invalid_argument& e) {
    for (const auto& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what() << " lacks " << p;
    }
  }
}

TEST(ClassSizes, BadFilesNameTheFileLineAndField) {
  const std::string head = "format: g2n-class-sizes/1\nclasses:\n";
  expectError("format: g2n-class-sizes/2\nclasses: {}\n", {"sizes.yaml", "format"});
  expectError("classes: [1, 2\n", {"sizes.yaml", "not valid YAML"});
  expectError(head + "  car: {length_m: 3.9, height_m: 1.5, source: x}\n",
              {"sizes.yaml:3", "classes.car.width_m", "missing"});
  expectError(head + "  car: {length_m: 3.9, width_m: wide, height_m: 1.5, source: x}\n",
              {"sizes.yaml:3", "classes.car.width_m", "expected a number"});
  expectError(head + "  car: {length_m: -3.9, width_m: 1.6, height_m: 1.5, source: x}\n",
              {"sizes.yaml:3", "classes.car.length_m", "positive"});
  expectError(head + "  car: {length_m: 1.0, width_m: 1.6, height_m: 1.5, source: x}\n",
              {"classes.car.width_m", "must not exceed length_m"});
  expectError(head + "  car: {length_m: 3.9, width_m: 1.6, height_m: 1.5}\n",
              {"classes.car.source", "missing"});
  expectError(head + "  car: {length_m: 3.9, width_m: 1.6, height_m: 1.5, source: x, mass: 2}\n",
              {"sizes.yaml:3", "classes.car.mass", "unknown key"});
  expectError(head + "  car: 3.9\n", {"classes.car", "expected"});
  expectError("format: g2n-class-sizes/1\nsizes: {}\n", {"sizes.yaml:2", "sizes", "unknown key"});
}

TEST(ClassSizes, SetValidatesAndFindLooksUpByName) {
  ClassSizeTable t;
  EXPECT_TRUE(t.empty());
  t.set("bus", ClassSizePrior{12.0, 2.55, 3.2, "test"});
  ASSERT_TRUE(t.find("bus").has_value());
  EXPECT_FALSE(t.find("Bus").has_value());  // names are exact PSG class names
  EXPECT_THROW(t.set("bus", ClassSizePrior{12.0, 0.0, 3.2, "test"}), std::invalid_argument);
  t.set("spaceship", ClassSizePrior{50.0, 20.0, 10.0, "test"});
  try {
    t.requireKnownClasses(LabelSpace::psg(), "my table");
    ADD_FAILURE() << "spaceship accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("spaceship"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("my table"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace g2n
