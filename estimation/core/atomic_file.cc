#include "core/atomic_file.h"

#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace aida {

void WriteFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write,
                         bool binary) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (path.has_parent_path()) fs::create_directories(path.parent_path(), ec);
  if (ec) throw InputError({path.string(), 0, ""}, "cannot create directory: " + ec.message());
  const fs::path tmp = path.string() + ".tmp." + std::to_string(::getpid());
  try {
    std::ofstream out(tmp, binary ? std::ios::binary | std::ios::trunc : std::ios::trunc);
    if (!out) throw InputError({path.string(), 0, ""}, std::string("cannot open for writing: ") + std::strerror(errno));
    write(out);
    out.flush();
    if (!out) throw InputError({path.string(), 0, ""}, "write failed (disk full?)");
    out.close();
    fs::rename(tmp, path, ec);
    if (ec) throw InputError({path.string(), 0, ""}, "cannot rename temporary file: " + ec.message());
  } catch (...) {
    fs::remove(tmp, ec);
    throw;
  }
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
  tmp_ = path.string() + ".tmp." + std::to_string(::getpid());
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
  file_->flush();
  const bool ok = static_cast<bool>(*file_);
  file_->close();
  if (!ok || !*file_) throw InputError({path_.string(), 0, ""}, "write failed (disk full?)");  // the destructor removes tmp_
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

}  // namespace aida
