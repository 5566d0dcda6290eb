#include "sumo/netconvert.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fstream>

#include "core/error.h"

extern char** environ;

namespace aida::sumo {
namespace {

namespace fs = std::filesystem;

// Runs `argv` (argv[0] searched on PATH) with stdout and stderr written to `log`; returns the exit status
// (128 + signal when killed). Throws InputError naming `source` when the program cannot be started.
int RunProgram(const std::vector<std::string>& argv, const fs::path& log, const std::string& source) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, args[0], &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError({source, 0, "netconvert"}, "cannot start '" + argv[0] + "': " + std::strerror(rc));
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR)
      throw InputError({source, 0, "netconvert"}, std::string("waitpid failed: ") + std::strerror(errno));
  }
  if (WIFEXITED(status)) return WEXITSTATUS(status);
  if (WIFSIGNALED(status)) return 128 + WTERMSIG(status);
  return 255;
}

// netconvert's error lines from its log (the last lines when it printed none), for the exception message.
std::string ErrorsOf(const fs::path& log) {
  std::ifstream in(log);
  std::vector<std::string> lines, errors;
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("Error", 0) == 0) errors.push_back(line);
    lines.push_back(line);
  }
  if (errors.empty()) errors.assign(lines.end() - std::min<std::ptrdiff_t>(5, lines.size()), lines.end());
  std::string text;
  for (const std::string& e : errors) text += (text.empty() ? "" : " | ") + e;
  return text.empty() ? std::string("(no output)") : text;
}

}  // namespace

void RunNetconvert(const std::vector<std::string>& argv, const fs::path& log, const std::string& source) {
  const int status = RunProgram(argv, log, source);
  if (status != 0) {
    throw InputError({source, 0, "netconvert"}, "netconvert failed (exit status " + std::to_string(status) + "): " + ErrorsOf(log) +
                                                    " (log: " + log.string() + ")");
  }
}

}  // namespace aida::sumo
