// What every fuzz target shares: the input as text, split into the parts of a multi-file input, written to
// scratch files for the readers that take a path, and the invariant every reader must keep.
//
// Invariant (issue 18): any input gives a valid result or the project's InputError. Any other exception
// escapes the target and libFuzzer reports it as a crash (uncaught exception -> abort), as it does for the
// sanitizers' findings, a run longer than -timeout or more memory than -rss_limit_mb.
#pragma once

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>
#include <vector>

#include "core/error.h"

namespace aida::fuzz {

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

// The parts of an input that stands for several files, separated by lines "=====" (a seed is the files
// concatenated with that line between them). Missing parts are empty.
inline std::vector<std::string_view> SplitParts(std::string_view text, std::size_t parts) {
  static constexpr std::string_view kSeparator = "\n=====\n";
  std::vector<std::string_view> out;
  while (out.size() + 1 < parts) {
    const std::size_t at = text.find(kSeparator);
    if (at == std::string_view::npos) break;
    out.push_back(text.substr(0, at + 1));
    text.remove_prefix(at + kSeparator.size());
  }
  out.push_back(text);
  out.resize(parts);
  return out;
}

// A folder of this process's own in /dev/shm (memory: no disk traffic per execution), removed when the
// program exits (libFuzzer ends a campaign with exit()); the targets overwrite the same few files every
// execution.
class Scratch {
 public:
  Scratch() {
    const std::filesystem::path base = std::filesystem::exists("/dev/shm") ? "/dev/shm" : std::filesystem::temp_directory_path();
    dir_ = base / ("aida-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() {
    std::error_code ignored;
    std::filesystem::remove_all(dir_, ignored);
  }
  const std::filesystem::path& dir() const { return dir_; }

 private:
  std::filesystem::path dir_;
};

inline const std::filesystem::path& ScratchDir() {
  static const Scratch scratch;
  return scratch.dir();
}

inline std::filesystem::path WriteScratch(const std::string& name, std::string_view bytes) {
  const std::filesystem::path path = ScratchDir() / name;
  std::ofstream(path, std::ios::binary | std::ios::trunc).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return path;
}

// Runs `read`; the project's InputError is the one accepted failure.
template <class Read>
int Guarded(Read&& read) {
  try {
    read();
  } catch (const InputError&) {
  }
  return 0;
}

}  // namespace aida::fuzz
