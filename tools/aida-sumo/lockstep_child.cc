#include "lockstep_child.h"

#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <exception>
#include <stdexcept>

#include "core/child_process.h"

namespace aida::sumo_cli {

namespace {

// The child's reply to every request: status 0 and the cost, or status 1 and `message_bytes` of text after it.
struct Reply {
  int status = 0;
  BlockCost cost;
  int message_bytes = 0;
};

// Whole-buffer transfers on a stream socket; false on EOF or an error (the other side is gone).
bool SendAll(int fd, const void* data, std::size_t bytes) {
  const char* p = static_cast<const char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::send(fd, p, bytes, MSG_NOSIGNAL);  // no SIGPIPE when the other side died
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

bool ReceiveAll(int fd, void* data, std::size_t bytes) {
  char* p = static_cast<char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::recv(fd, p, bytes, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    p += n;
    bytes -= static_cast<std::size_t>(n);
  }
  return true;
}

[[noreturn]] void ServeAndExit(int fd, const std::function<std::unique_ptr<SteppedRun>()>& make) {
  const auto fail = [fd](const std::string& message) {
    const Reply r{1, {}, static_cast<int>(message.size())};
    if (SendAll(fd, &r, sizeof r)) SendAll(fd, message.data(), message.size());
    ::_exit(1);
  };
  try {
    std::unique_ptr<SteppedRun> run = make();
    const Reply ready;
    if (!SendAll(fd, &ready, sizeof ready)) ::_exit(1);
    int steps = 0;
    while (ReceiveAll(fd, &steps, sizeof steps)) {
      Reply r;
      r.cost = steps > 0 ? run->Advance(steps) : run->Finish();
      if (!SendAll(fd, &r, sizeof r)) break;
      if (steps == 0) break;
    }
    run.reset();  // closes the simulation before the process ends
  } catch (const std::exception& e) {
    fail(e.what());
  } catch (...) {
    fail("unknown exception");
  }
  ::_exit(0);
}

}  // namespace

LockstepChild::LockstepChild(std::string name, std::function<std::unique_ptr<SteppedRun>()> make) : name_(std::move(name)) {
  int pair[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, pair) != 0) {
    throw std::runtime_error(name_ + ": socketpair failed: " + std::strerror(errno));
  }
  const pid_t parent = ::getpid();
  pid_ = ::fork();
  if (pid_ < 0) {
    const int e = errno;
    ::close(pair[0]);
    ::close(pair[1]);
    throw std::runtime_error(name_ + ": fork failed: " + std::strerror(e));
  }
  if (pid_ == 0) {
    ::close(pair[0]);
    // Ctrl-C goes to the parent, which kills its children: the child keeps no handler of the parent's.
    ::signal(SIGINT, SIG_IGN);
    ::signal(SIGTERM, SIG_DFL);
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0 || ::getppid() != parent) ::_exit(1);
    ServeAndExit(pair[1], make);
  }
  ::close(pair[1]);
  socket_ = pair[0];
}

LockstepChild::~LockstepChild() {
  if (socket_ >= 0) ::close(socket_);
  if (pid_ > 0) {
    ::kill(pid_, SIGKILL);
    int status = 0;
    while (::waitpid(pid_, &status, 0) < 0 && errno == EINTR) {
    }
  }
}

BlockCost LockstepChild::Request(int steps) {
  Reply r;
  if (steps >= 0 && !SendAll(socket_, &steps, sizeof steps)) r.status = -1;
  if (r.status == 0 && !ReceiveAll(socket_, &r, sizeof r)) r.status = -1;
  if (r.status == 0) return r.cost;
  std::string message;
  if (r.status == 1 && r.message_bytes > 0) {
    message.resize(static_cast<std::size_t>(r.message_bytes));
    if (!ReceiveAll(socket_, message.data(), message.size())) message.clear();
  }
  const int exit_status = WaitForExit(pid_);
  pid_ = -1;
  if (message.empty()) message = "its process ended with status " + std::to_string(exit_status);
  throw std::runtime_error(name_ + ": " + message);
}

void LockstepChild::WaitReady() { Request(-1); }

BlockCost LockstepChild::Advance(int steps) {
  if (steps <= 0) throw std::invalid_argument(name_ + ": a block has at least one step");
  return Request(steps);
}

BlockCost LockstepChild::Finish() {
  const BlockCost last = Request(0);
  WaitForExit(pid_);
  pid_ = -1;
  return last;
}

}  // namespace aida::sumo_cli
