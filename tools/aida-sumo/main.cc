// `aida-sumo`: trained AIDA, IDM and BC models drive SUMO vehicles (libsumo, in-process).
#include <string>

#include "command.h"
#include "common/cli_main.h"
#include "core/error.h"
#include "core/code_version.h"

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
  app.set_version_flag("--version", aida::CodeVersion());
  using namespace aida::sumo_cli;
  return aida::cli_main::RunSubcommands(app, "aida-sumo", {RegisterRun, RegisterReplay, RegisterBench, RegisterStudy}, argc, argv);
}
