// `aida-sumo`: trained AIDA, IDM and BC models drive SUMO vehicles (libsumo, in-process).
#include <cstdio>
#include <vector>

#include "command.h"
#include "core/error.h"

namespace aida::sumo_cli {

int ParseSpeedMode(const std::string& text) {
  if (text == "model") return 0;
  if (text == "safe") return 31;
  try {
    std::size_t used = 0;
    const int mode = std::stoi(text, &used);
    if (used == text.size() && mode >= 0 && mode < 128) return mode;
  } catch (const std::exception&) {
  }
  throw InputError({"--speed-mode", 0, ""}, "'" + text + "' is not model, safe or a SUMO speed mode 0..127");
}

}  // namespace aida::sumo_cli

int main(int argc, char** argv) {
  CLI::App app{"aida-sumo: trained driver models drive SUMO vehicles (libsumo, in-process).", "aida-sumo"};
  app.set_version_flag("--version", AIDA_CODE_VERSION);
  app.require_subcommand(1);
  std::vector<std::pair<CLI::App*, aida::sumo_cli::CommandRunner>> commands;
  for (auto registrar : {aida::sumo_cli::RegisterRun, aida::sumo_cli::RegisterReplay, aida::sumo_cli::RegisterBench}) {
    const std::size_t before = app.get_subcommands({}).size();
    aida::sumo_cli::CommandRunner run = registrar(app);
    commands.emplace_back(app.get_subcommands({})[before], std::move(run));
  }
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
    std::fprintf(stderr, "aida-sumo: error: %s\n", e.what());
    return aida::kExitInputError;
  }
  return aida::kExitUsage;
}
