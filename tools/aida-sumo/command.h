// Subcommands of `aida-sumo` register themselves on the CLI11 app and return the function that runs them.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>
#include <string>

namespace aida::sumo_cli {

using CommandRunner = std::function<int()>;

CommandRunner RegisterRun(CLI::App& app);
CommandRunner RegisterReplay(CLI::App& app);
CommandRunner RegisterBench(CLI::App& app);
CommandRunner RegisterStudy(CLI::App& app);

// "model" -> 0 (the model alone), "safe" -> 31 (SUMO's safety envelope), or a SUMO speed-mode integer.
int ParseSpeedMode(const std::string& text);

}  // namespace aida::sumo_cli
