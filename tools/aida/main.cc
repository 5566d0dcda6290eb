// `aida`: the estimation-side command-line program (generate, convert, preprocess, train, evaluate, paper).
#include "command.h"
#include "common/cli_main.h"
#include "core/allocator_tuning.h"
#include "core/error.h"
#include "core/code_version.h"

int main(int argc, char** argv) {
  aida::TuneAllocatorForLargeTemporaries();
  CLI::App app{"AIDA-SUMO: learn interpretable active-inference car-following models from trajectories.", "aida"};
  app.set_version_flag("--version", aida::CodeVersion());
  using namespace aida::cli;
  return aida::cli_main::RunSubcommands(
      app, "aida", {RegisterGenerate, RegisterConvert, RegisterPreprocess, RegisterDiscretise, RegisterTrain, RegisterInspect, RegisterEdit, RegisterEvaluate, RegisterPaper, RegisterPaperTask, RegisterSweep}, argc,
      argv);
}
