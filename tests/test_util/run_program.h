// Runs one of the project's programs for end-to-end tests, capturing its exit code and output.
#pragma once

#include <signal.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <string>

extern char** environ;

namespace aida::testing {

struct RunResult {
  int exit_code = 0;
  std::string output;  // stdout and stderr
};

// `binary args` through the shell (args are shell words).
inline RunResult RunProgram(const std::string& binary, const std::string& args) {
  const std::string command = binary + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  RunResult r;
  std::array<char, 4096> buffer;
  std::size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.output.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

// Starts `binary args` in the background with its output in `log`; returns the pid (> 0). Aborts the test
// program when /bin/sh cannot start: a pid of -1 handed to kill() would signal every process.
inline pid_t StartProgram(const std::string& binary, const std::string& args, const std::string& log) {
  const std::string command = "exec " + binary + " " + args + " > '" + log + "' 2>&1";
  const char* argv[] = {"/bin/sh", "-c", command.c_str(), nullptr};
  pid_t pid = 0;
  if (posix_spawn(&pid, "/bin/sh", nullptr, nullptr, const_cast<char* const*>(argv), environ) != 0 || pid <= 0) {
    std::fprintf(stderr, "StartProgram: cannot start /bin/sh for %s\n", binary.c_str());
    std::abort();
  }
  return pid;
}

// Waits for `pid`; its exit code, or -signal when a signal ended it.
inline int WaitProgram(pid_t pid) {
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0) return -1000;
  return WIFEXITED(status) ? WEXITSTATUS(status) : -WTERMSIG(status);
}

}  // namespace aida::testing
