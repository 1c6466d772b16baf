#pragma once
// Subcommands register themselves here from their own cmd_*.cpp file:
//
//   namespace {
//   const bool registered = g2n::cli::registerCommand(
//       "sim", "Simulate a world and write a g2n-seq/1 sequence", [](CLI::App& sub) {
//         auto opts = std::make_shared<SimOptions>();
//         sub.add_option("--seed", opts->seed, "Random seed");
//         return [opts] { return runSim(*opts); };  // returns the exit code
//       });
//   }

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace g2n::cli {

using CommandAction = std::function<int()>;
using CommandSetup = std::function<CommandAction(CLI::App& sub)>;

struct CommandSpec {
  std::string name;
  std::string help;
  CommandSetup setup;
};

bool registerCommand(std::string name, std::string help, CommandSetup setup);
const std::vector<CommandSpec>& registeredCommands();

// Exit codes shared by all subcommands.
inline constexpr int kExitOk = 0;
inline constexpr int kExitError = 1;       // bad input, failed run: message on stderr
inline constexpr int kExitUsage = 2;       // bad flags (CLI11)

}  // namespace g2n::cli
