// Model files (JSON, every model type): read, made into an agent, and stepped on a few observations, as
// evaluation and the closed loop do.
#include <random>

#include "features/car_following_features.h"
#include "fuzz_input.h"
#include "model_io/agent_factory.h"
#include "model_io/model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return aida::fuzz::Guarded([&] {
    const auto path = aida::fuzz::WriteScratch("model.json", aida::fuzz::AsText(data, size));
    const auto agent = aida::model_io::MakeAgent(aida::model_io::ReadModelFile(path), path.string());
    std::mt19937_64 rng(1);
    for (const double gap_m : {30.0, 8.0, 2.0, aida::features::kNoLeadGap_m}) {
      agent->Observe({gap_m, -2.0, -0.1, 12.0});
      const double accel_mps2 = agent->SampleAcceleration(rng);
      // A model that loads must drive: a finite command from finite observations.
      if (!std::isfinite(accel_mps2)) __builtin_trap();
    }
  });
}
