// INTERACTION track CSV (vehicle_tracks_NNN.csv).
#include "fuzz_input.h"
#include "interaction/track_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return aida::fuzz::Guarded([&] { aida::interaction::ParseTrackCsv(aida::fuzz::AsText(data, size), "fuzz_tracks.csv"); });
}
