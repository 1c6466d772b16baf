#include <algorithm>
#include <cstdio>
#include <exception>
#include <map>

#include "command.hpp"

namespace g2n::cli {

namespace {
std::vector<CommandSpec>& registry() {
  static std::vector<CommandSpec> commands;
  return commands;
}
}  // namespace

bool registerCommand(std::string name, std::string help, CommandSetup setup) {
  registry().push_back(CommandSpec{std::move(name), std::move(help), std::move(setup)});
  return true;
}

const std::vector<CommandSpec>& registeredCommands() { return registry(); }

}  // namespace g2n::cli

int main(int argc, char** argv) {
  CLI::App app{"graph2nav: layered 3D scene graphs with object relations from posed RGB-D / "
               "LiDAR-camera keyframes, and object search on them"};
  app.set_version_flag("--version", std::string("graph2nav ") + G2N_VERSION);
  app.require_subcommand(1);

  auto specs = g2n::cli::registeredCommands();
  std::sort(specs.begin(), specs.end(),
            [](const auto& a, const auto& b) { return a.name < b.name; });
  std::map<CLI::App*, g2n::cli::CommandAction> actions;
  for (const auto& spec : specs) {
    CLI::App* sub = app.add_subcommand(spec.name, spec.help);
    actions[sub] = spec.setup(*sub);
  }

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : g2n::cli::kExitUsage;
  }

  for (const auto& [sub, action] : actions) {
    if (sub->parsed()) {
      try {
        return action();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "graph2nav %s: error: %s\n", sub->get_name().c_str(), e.what());
        return g2n::cli::kExitError;
      }
    }
  }
  return g2n::cli::kExitUsage;
}
