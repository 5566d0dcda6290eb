// highD recording: NN_tracks.csv, NN_tracksMeta.csv and NN_recordingMeta.csv (the input's three parts, in
// that order), read and converted to the INTERACTION layout.
#include "fuzz_input.h"
#include "interaction/highd_convert.h"
#include "interaction/highd_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = aida::fuzz::SplitParts(aida::fuzz::AsText(data, size), 3);
  return aida::fuzz::Guarded([&] {
    aida::interaction::ConvertHighd(
        aida::interaction::ParseHighd(parts[0], "01_tracks.csv", parts[1], "01_tracksMeta.csv", parts[2], "01_recordingMeta.csv"));
  });
}
