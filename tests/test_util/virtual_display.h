// An X server for one test (Xvfb), for sumo-gui runs without a screen.
#pragma once

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <string>

extern char** environ;

namespace aida::testing {

// Started with -displayfd, Xvfb picks a free display number itself and writes it once it accepts
// connections. So parallel tests need no display-number search, and nothing waits on xvfb-run's
// readiness signal, which can arrive before xvfb-run's `wait` (that wait then lasts until Xvfb exits:
// a hang). display() is empty when the server could not start within kStart_ms; the destructor stops it.
class VirtualDisplay {
 public:
  static constexpr int kStart_ms = 60000;

  VirtualDisplay() {
    int fds[2];
    if (::pipe2(fds, O_CLOEXEC) != 0) return;
    posix_spawn_file_actions_t actions;
    posix_spawn_file_actions_init(&actions);
    posix_spawn_file_actions_adddup2(&actions, fds[1], kDisplayFd);  // the dup is not close-on-exec
    const std::string fd = std::to_string(kDisplayFd);
    const char* argv[] = {"Xvfb", "-displayfd", fd.c_str(), "-screen", "0", "1280x1024x24", "-nolisten", "tcp", nullptr};
    if (posix_spawnp(&pid_, "Xvfb", &actions, nullptr, const_cast<char* const*>(argv), environ) != 0) pid_ = -1;
    posix_spawn_file_actions_destroy(&actions);
    ::close(fds[1]);
    std::string number;
    pollfd ready{fds[0], POLLIN, 0};
    char c = 0;
    while (pid_ > 0 && ::poll(&ready, 1, kStart_ms) == 1 && ::read(fds[0], &c, 1) == 1 && c != '\n') number += c;
    ::close(fds[0]);
    if (c == '\n' && !number.empty()) display_ = ":" + number;
  }
  ~VirtualDisplay() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    int status = 0;
    ::waitpid(pid_, &status, 0);
  }
  VirtualDisplay(const VirtualDisplay&) = delete;
  VirtualDisplay& operator=(const VirtualDisplay&) = delete;

  const std::string& display() const { return display_; }

 private:
  static constexpr int kDisplayFd = 3;
  pid_t pid_ = -1;
  std::string display_;
};

}  // namespace aida::testing
