// The preprocess configuration (JSON: lanelet groups, merge lanelets, thresholds).
#include "fuzz_input.h"
#include "preprocess/scenario_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return aida::fuzz::Guarded(
      [&] { aida::preprocess::ReadScenarioConfig(aida::fuzz::WriteScratch("config.json", aida::fuzz::AsText(data, size))); });
}
