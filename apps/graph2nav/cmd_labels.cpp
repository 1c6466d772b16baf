// `graph2nav labels`: print the label space (classes with thing/stuff/large, predicates).
#include <cstdio>
#include <memory>

#include "command.hpp"
#include "g2n/core/label_space.hpp"

namespace {

struct LabelsOptions {
  bool predicates = false;
};

int runLabels(const LabelsOptions& opts) {
  const auto& labels = g2n::LabelSpace::psg();
  if (opts.predicates) {
    for (std::size_t i = 0; i < labels.numPredicates(); ++i) {
      std::printf("%3zu  %s\n", i, labels.predicateName(static_cast<g2n::PredicateId>(i)).c_str());
    }
    return 0;
  }
  for (std::size_t i = 0; i < labels.numClasses(); ++i) {
    const auto c = static_cast<g2n::ClassId>(i);
    std::printf("%3zu  %-24s %-5s%s\n", i, labels.className(c).c_str(),
                labels.isThing(c) ? "thing" : "stuff", labels.isLarge(c) ? "  large" : "");
  }
  std::printf("%zu classes (%zu things, %zu stuff), %zu predicates\n", labels.numClasses(),
              labels.numThingClasses(), labels.numClasses() - labels.numThingClasses(),
              labels.numPredicates());
  return 0;
}

const bool registered = g2n::cli::registerCommand(
    "labels", "Print the label space (PSG classes and predicates)", [](CLI::App& sub) {
      auto opts = std::make_shared<LabelsOptions>();
      sub.add_flag("--predicates", opts->predicates, "List predicates instead of classes");
      return [opts] { return runLabels(*opts); };
    });

}  // namespace
