// `aida`: the estimation-side command-line program (generate, preprocess, train, evaluate, paper).
#include <cstdio>
#include <vector>

#include "command.h"
#include "core/allocator_tuning.h"
#include "core/error.h"

int main(int argc, char** argv) {
  aida::TuneAllocatorForLargeTemporaries();
  CLI::App app{"AIDA-SUMO: learn interpretable active-inference car-following models from trajectories.", "aida"};
  app.set_version_flag("--version", AIDA_CODE_VERSION);
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, aida::cli::CommandRunner>> commands;
  const auto add = [&](aida::cli::CommandRunner (*registrar)(CLI::App&)) {
    const std::size_t before = app.get_subcommands({}).size();
    aida::cli::CommandRunner run = registrar(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  };
  add(aida::cli::RegisterGenerate);
  add(aida::cli::RegisterPreprocess);
  add(aida::cli::RegisterDiscretise);
  add(aida::cli::RegisterTrain);
  add(aida::cli::RegisterInspect);
  add(aida::cli::RegisterEvaluate);
  add(aida::cli::RegisterPaper);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? aida::kExitOk : aida::kExitUsage;
  }
  try {
    for (auto& [sub, run] : commands) {
      if (sub->parsed()) return run();
    }
  } catch (const aida::InputError& e) {
    std::fprintf(stderr, "aida: error: %s\n", e.what());
    return aida::kExitInputError;
  }
  return aida::kExitUsage;
}
