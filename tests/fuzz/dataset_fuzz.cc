// The preprocessed dataset file (.aidads, DATASET_FORMAT.md). The file ends in an FNV-1a hash of
// everything after the magic; the target rewrites it to match the mutated bytes, so inputs reach the
// header and payload checks instead of all stopping at the hash check (which the unit tests cover).
#include <cstring>

#include "core/hash.h"
#include "fuzz_input.h"
#include "preprocess/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  constexpr std::size_t kMagic = 8, kHash = 8;
  std::string bytes(aida::fuzz::AsText(data, size));
  if (bytes.size() >= kMagic + kHash) {
    aida::Fnv1a64 hash;
    hash.Update(bytes.data() + kMagic, bytes.size() - kMagic - kHash);
    const std::uint64_t value = hash.value();  // little-endian, as the format says (x86-64)
    std::memcpy(bytes.data() + bytes.size() - kHash, &value, kHash);
  }
  return aida::fuzz::Guarded([&] { aida::preprocess::ReadDataset(aida::fuzz::WriteScratch("data.aidads", bytes)); });
}
