// Writing output files so that a reader never sees half a file.
#pragma once

#include <filesystem>
#include <functional>
#include <iosfwd>
#include <memory>
#include <string>
#include <vector>

namespace aida {

// Writes `path` by calling `write` on a stream to a temporary file in the same directory, then renames it
// over `path` (atomic on POSIX). If `write` throws or the stream fails, the temporary file is removed, any
// previous `path` is left untouched, and an InputError naming `path` is thrown (the original exception is
// rethrown when it was an InputError). Parent directories are created.
void WriteFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                         bool binary = false);

// The streaming form, for outputs written over a whole run: Open writes to a temporary file beside `path`,
// Commit closes and renames it over `path`; destroyed without Commit (an error ended the run), it removes
// the temporary file, so `path` is never half written. InputError naming `path` when it cannot be written.
class AtomicFileWriter {
 public:
  AtomicFileWriter();
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void Open(const std::filesystem::path& path);
  bool is_open() const;
  std::ostream& stream();
  void Commit();  // no-op when not open

 private:
  std::filesystem::path path_, tmp_;
  std::unique_ptr<std::ofstream> file_;
};

// Checks, before any work, that an output can be written there later, and creates nothing (a refused run
// leaves no trace). RequireWritableFile: `path` is not a directory and its nearest existing ancestor is a
// writable directory. RequireWritableDirectory: `path` is a directory or does not exist yet, and its nearest
// existing ancestor is a writable directory. InputError naming `path` and `option` otherwise.
void RequireWritableFile(const std::filesystem::path& path, const std::string& option);
void RequireWritableDirectory(const std::filesystem::path& path, const std::string& option);

// The temporary name this process writes `path` under before renaming it: "<path>.tmp.<pid>". Also for
// outputs a child program writes for us (gnuplot's PNGs), so a killed run's leftovers carry a dead pid.
std::filesystem::path TemporaryPathFor(const std::filesystem::path& path);

// Removes, under `dir` (recursively), the temporary files "<name>.tmp.<pid>" of writers whose process no
// longer exists: what a run killed by SIGKILL (or a power cut) left behind; otherwise the writers remove
// them themselves as an error or a SIGINT/SIGTERM unwinds the stack, which SIGKILL never does. A writer that is
// a zombie, exiting, or has SIGKILL pending counts as gone (a killed run's jobs die just after it). Pids are
// this machine's (and PID namespace's): not for an output folder shared with writers on other hosts. Files of live processes are kept (a concurrent writer's, or a reused
// pid's: left alone, which is harmless). Returns the files removed.
std::vector<std::filesystem::path> RemoveStaleTemporaryFiles(const std::filesystem::path& dir);

// Reads a whole file into memory; throws InputError naming the path when it cannot be read.
std::string ReadWholeFile(const std::filesystem::path& path);

}  // namespace aida
