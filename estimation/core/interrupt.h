// SIGINT and SIGTERM as an orderly stop: the handler only records the signal; long loops (a SUMO run's
// steps, training's mini-batches) call ThrowIfInterrupted, and the exception unwinds through the
// AtomicFileWriters, whose destructors remove their temporary files, so an interrupted run leaves no
// half-written output. The program's main reports it and exits 128 + signal.
#pragma once

#include <atomic>
#include <signal.h>

#include <csignal>
#include <stdexcept>
#include <string>

namespace aida {

class Interrupted : public std::runtime_error {
 public:
  explicit Interrupted(int signal_number)
      : std::runtime_error("interrupted by signal " + std::to_string(signal_number)), signal_(signal_number) {}
  int signal_number() const { return signal_; }

 private:
  int signal_;
};

namespace detail {
inline std::atomic<int>& PendingSignal() {
  static std::atomic<int> pending{0};
  return pending;
}
inline void RecordSignal(int signal_number) { PendingSignal().store(signal_number); }
}  // namespace detail

// Installs the recording handler for SIGINT and SIGTERM, without SA_RESTART so that a blocking wait (the
// job pool's waitpid) returns EINTR and can check. SIGKILL cannot be caught and leaves the temporary
// files, which carry the pid in their name.
inline void InstallInterruptHandlers() {
  struct sigaction action {};
  action.sa_handler = detail::RecordSignal;
  sigemptyset(&action.sa_mask);
  action.sa_flags = 0;
  sigaction(SIGINT, &action, nullptr);
  sigaction(SIGTERM, &action, nullptr);
}

// True once SIGINT or SIGTERM arrived (for loops that must clean up before ThrowIfInterrupted).
inline bool InterruptRequested() { return detail::PendingSignal().load(std::memory_order_relaxed) != 0; }

inline void ThrowIfInterrupted() {
  if (InterruptRequested()) throw Interrupted(detail::PendingSignal().load());
}

}  // namespace aida
