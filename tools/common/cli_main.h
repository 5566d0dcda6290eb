// The common main() of the project's programs (aida, aida-sumo, aida-monitor): parse the command line with
// CLI11 (--help and --version exit 0, usage errors exit 2), run, and report an InputError as
// "<program>: error: <file, line, field and message>" with exit code 3 (core/error.h). Every other exception
// ends the same way, never as an abort: a filesystem error names its paths (exit 3: a path the user gave
// cannot be used), any other std::exception (a library's, e.g. libsumo's TraCIException) its message
// (exit 3), running out of memory exit 1.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <new>
#include <string>
#include <functional>
#include <initializer_list>
#include <utility>
#include <vector>

#include "core/error.h"
#include "core/interrupt.h"

namespace aida::cli_main {

// Parses, then calls `run` and returns its exit code.
inline int ParseAndRun(CLI::App& app, const char* program, int argc, char** argv, const std::function<int()>& run) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? kExitOk : kExitUsage;
  }
  InstallInterruptHandlers();
  try {
    return run();
  } catch (const Interrupted& e) {
    std::fprintf(stderr, "%s: %s; nothing half-written was left\n", program, e.what());
    return 128 + e.signal_number();
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitInputError;
  } catch (const std::filesystem::filesystem_error& e) {
    std::string paths = e.path1().string();
    if (!e.path2().empty()) paths += ", " + e.path2().string();
    std::fprintf(stderr, "%s: error: %s: %s\n", program, paths.c_str(), e.code().message().c_str());
    return kExitInputError;
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: error: out of memory\n", program);
    return kExitFailure;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program, e.what());
    return kExitInputError;
  }
}

// A program made of subcommands: each registrar adds one subcommand to `app` and returns the function that
// runs it; exactly one subcommand is required.
using Registrar = std::function<int()> (*)(CLI::App&);

inline int RunSubcommands(CLI::App& app, const char* program, std::initializer_list<Registrar> registrars, int argc, char** argv) {
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, std::function<int()>>> commands;
  for (Registrar registrar : registrars) {
    const std::size_t before = app.get_subcommands({}).size();
    std::function<int()> run = registrar(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  }
  return ParseAndRun(app, program, argc, argv, [&] {
    for (auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
    return kExitUsage;
  });
}

}  // namespace aida::cli_main
