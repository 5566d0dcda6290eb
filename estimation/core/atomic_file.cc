#include "core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace aida {

namespace {

// What a failed stream write reports: the system's reason (e.g. "No space left on device") when errno
// holds one.
std::string WriteFailure(int error) {
  return error != 0 ? std::string("write failed: ") + std::strerror(error) : std::string("write failed (disk full?)");
}

}  // namespace

void WriteFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                         bool binary) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw InputError({path.string(), 0, ""}, "cannot create directory: " + ec.message());
  const fs::path tmp = TemporaryPathFor(path);
  try {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw InputError({path.string(), 0, ""}, std::string("cannot open for writing: ") + std::strerror(errno));
    errno = 0;
    write(out);
    out.close();  // flushes: a full disk may show only here
    if (!out) throw InputError({path.string(), 0, ""}, WriteFailure(errno));
    fs::rename(tmp, path, ec);
    if (ec) throw InputError({path.string(), 0, ""}, "cannot rename temporary file: " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
}

namespace {

// The nearest existing ancestor of `start` (itself when it exists) must be a directory we may write in;
// errors name `path`, the output the user gave.
void RequireWritableAncestor(const std::filesystem::path& path, const std::filesystem::path& start, const std::string& option) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::path existing = fs::absolute(start, ec);
  while (!fs::exists(existing, ec) && existing.has_parent_path() && existing != existing.parent_path()) existing = existing.parent_path();
  if (!fs::is_directory(existing, ec)) {
    throw InputError({path.string(), 0, option}, "cannot write here: " + existing.string() + " is a file, not a directory");
  }
  if (::access(existing.c_str(), W_OK) != 0) {
    throw InputError({path.string(), 0, option}, "cannot write here: " + existing.string() + " is not writable");
  }
}

}  // namespace

void RequireWritableFile(const std::filesystem::path& path, const std::string& option) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError({path.string(), 0, option}, "is a directory, not a file");
  RequireWritableAncestor(path, path.has_parent_path() ? path.parent_path() : std::filesystem::path("."), option);
}

void RequireWritableDirectory(const std::filesystem::path& path, const std::string& option) {
  RequireWritableAncestor(path, path, option);
}

AtomicFileWriter::AtomicFileWriter() = default;

AtomicFileWriter::~AtomicFileWriter() {
  if (!file_) return;  // committed or never opened
  file_.reset();
  std::error_code ec;
  std::filesystem::remove(tmp_, ec);
}

void AtomicFileWriter::Open(const std::filesystem::path& path) {
  namespace fs = std::filesystem;
  path_ = path;
  tmp_ = TemporaryPathFor(path);
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw InputError({path.string(), 0, ""}, "cannot create directory: " + ec.message());
  file_ = std::make_unique<std::ofstream>(tmp_, std::ios::trunc);
  if (!*file_) {
    file_.reset();
    throw InputError({path.string(), 0, ""}, std::string("cannot open for writing: ") + std::strerror(errno));
  }
}

bool AtomicFileWriter::is_open() const { return file_ != nullptr; }

std::ostream& AtomicFileWriter::stream() { return *file_; }

void AtomicFileWriter::Commit() {
  if (!file_) return;
  errno = 0;
  file_->flush();
  const bool ok = static_cast<bool>(*file_);
  file_->close();
  if (!ok || !*file_) throw InputError({path_.string(), 0, ""}, WriteFailure(errno));  // the destructor removes tmp_
  std::error_code ec;
  std::filesystem::rename(tmp_, path_, ec);
  if (ec) throw InputError({path_.string(), 0, ""}, "cannot rename temporary file: " + ec.message());
  file_.reset();
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError({path.string(), 0, ""}, std::string("cannot open: ") + std::strerror(errno));
  std::ostringstream buffer;
  buffer << in.rdbuf();
  if (in.bad()) throw InputError({path.string(), 0, ""}, "read failed");
  return std::move(buffer).str();
}

std::filesystem::path TemporaryPathFor(const std::filesystem::path& path) { return path.string() + ".tmp." + std::to_string(::getpid()); }

namespace {

// Whether process `pid` may still write its temporary file: it exists, and it is neither a zombie nor on its
// way out. A job killed with its parent (PR_SET_PDEATHSIG) outlives it briefly: with SIGKILL pending until it
// next runs, then exiting (PF_EXITING), then a zombie until it is reaped. A rerun started at once saw such a
// job alive and kept its file (CI, AidaCli.PaperKilledMidwayResumesWithTheSameResults). Without /proc, or for
// another user's process, it counts as alive.
bool MayStillWrite(pid_t pid) {
  if (::kill(pid, 0) != 0 && errno == ESRCH) return false;
  const std::string proc = "/proc/" + std::to_string(pid);
  std::ifstream stat(proc + "/stat");
  std::string line;
  if (!std::getline(stat, line)) return true;
  // proc(5): pid (comm) state ppid pgrp session tty_nr tpgid flags ...; comm may hold spaces and parentheses.
  std::istringstream fields(line.substr(line.rfind(')') + 1));
  char state = 0;
  long ignored = 0;
  unsigned long flags = 0;
  fields >> state >> ignored >> ignored >> ignored >> ignored >> ignored >> flags;
  constexpr unsigned long kPfExiting = 0x4;  // include/linux/sched.h
  if (state == 'Z' || state == 'X' || (fields && (flags & kPfExiting) != 0)) return false;
  std::ifstream status(proc + "/status");
  for (std::string entry; std::getline(status, entry);) {
    if (entry.rfind("SigPnd:", 0) != 0 && entry.rfind("ShdPnd:", 0) != 0) continue;
    const unsigned long long pending = std::stoull(entry.substr(7), nullptr, 16);
    if ((pending >> (SIGKILL - 1)) & 1) return false;
  }
  return true;
}

}  // namespace

std::vector<std::filesystem::path> RemoveStaleTemporaryFiles(const std::filesystem::path& dir) {
  namespace fs = std::filesystem;
  std::vector<fs::path> removed;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return removed;
  for (auto it = fs::recursive_directory_iterator(dir, fs::directory_options::skip_permission_denied, ec); !ec && it != fs::end(it);
       it.increment(ec)) {
    if (!it->is_regular_file(ec)) continue;
    const std::string name = it->path().filename().string();
    const std::size_t at = name.rfind(".tmp.");
    if (at == std::string::npos || at + 5 == name.size()) continue;
    const std::string digits = name.substr(at + 5);
    if (digits.find_first_not_of("0123456789") != std::string::npos || digits.size() > 9) continue;
    const auto pid = static_cast<pid_t>(std::stol(digits));
    if (pid <= 0 || MayStillWrite(pid)) continue;  // a live writer's (or not ours to ask): kept
    if (fs::remove(it->path(), ec)) removed.push_back(it->path());
  }
  return removed;
}

}  // namespace aida
