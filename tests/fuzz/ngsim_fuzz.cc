// NGSIM trajectories (original whitespace form or the data portal's CSV), read and converted to the
// INTERACTION layout.
#include "fuzz_input.h"
#include "interaction/ngsim_convert.h"
#include "interaction/ngsim_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return aida::fuzz::Guarded([&] {
    aida::interaction::ConvertNgsim({aida::interaction::ParseNgsim(aida::fuzz::AsText(data, size), "trajectories-fuzz.txt")});
  });
}
