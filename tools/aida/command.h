// Subcommands of the `aida` program register themselves on the CLI11 app and return the function that
// runs them. A run returns an exit code (core/error.h); InputError escapes to main, which reports it.
#pragma once

#include <CLI/CLI.hpp>
#include <functional>

namespace aida::cli {

using CommandRunner = std::function<int()>;

CommandRunner RegisterGenerate(CLI::App& app);
CommandRunner RegisterConvert(CLI::App& app);
CommandRunner RegisterPreprocess(CLI::App& app);
CommandRunner RegisterDiscretise(CLI::App& app);
CommandRunner RegisterTrain(CLI::App& app);
CommandRunner RegisterInspect(CLI::App& app);
CommandRunner RegisterEdit(CLI::App& app);
CommandRunner RegisterEvaluate(CLI::App& app);
CommandRunner RegisterPaper(CLI::App& app);
CommandRunner RegisterPaperTask(CLI::App& app);
CommandRunner RegisterSweep(CLI::App& app);

}  // namespace aida::cli
