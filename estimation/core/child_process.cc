#include "core/child_process.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "core/error.h"

namespace aida {

pid_t SpawnWithLog(const std::vector<std::string>& argv, const std::filesystem::path& log, bool append) {
  std::vector<char*> args;
  for (const std::string& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  // The child reports a failure before exec (errno, and which step) on a close-on-exec pipe: a successful
  // exec closes it unwritten, so the parent's read returns 0.
  int report[2];
  if (::pipe2(report, O_CLOEXEC) != 0) throw InputError({"child process", 0, ""}, std::string("pipe failed: ") + std::strerror(errno));
  const pid_t parent = ::getpid();
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(report[0]);
    ::close(report[1]);
    throw InputError({"child process", 0, ""}, "cannot start '" + argv[0] + "': fork failed: " + std::strerror(e));
  }
  if (pid == 0) {
    // Only async-signal-safe calls from here to exec.
    struct Failure {
      int step, error;
    };
    const auto fail = [&](int step) {
      const Failure f{step, errno};
      [[maybe_unused]] const ssize_t n = ::write(report[1], &f, sizeof f);
      ::_exit(127);
    };
    // The parent's SIGTERM handler (which only records the signal) and its signal mask are inherited until
    // exec: reset both, so the death signal below kills at once even before exec.
    struct sigaction default_action {};
    default_action.sa_handler = SIG_DFL;
    ::sigaction(SIGTERM, &default_action, nullptr);
    ::sigaction(SIGINT, &default_action, nullptr);
    sigset_t none;
    ::sigemptyset(&none);
    ::sigprocmask(SIG_SETMASK, &none, nullptr);
    if (::prctl(PR_SET_PDEATHSIG, SIGKILL) != 0) fail(0);
    if (::getppid() != parent) ::_exit(128 + SIGKILL);  // the parent died before the death signal was armed
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC | (append ? O_APPEND : O_TRUNC), 0644);
    if (fd < 0) fail(1);
    if (::dup2(fd, STDOUT_FILENO) < 0 || ::dup2(fd, STDERR_FILENO) < 0) fail(1);
    ::execvp(args[0], args.data());
    fail(2);
  }
  ::close(report[1]);
  struct {
    int step, error;
  } failure{};
  ssize_t n;
  while ((n = ::read(report[0], &failure, sizeof failure)) < 0 && errno == EINTR) {
  }
  ::close(report[0]);
  if (n == static_cast<ssize_t>(sizeof failure)) {
    int ignored = 0;
    while (::waitpid(pid, &ignored, 0) < 0 && errno == EINTR) {
    }
    static constexpr const char* kSteps[] = {"arming the parent-death signal", "opening its log", "exec"};
    const std::string where = failure.step == 1 ? " (" + log.string() + ")" : "";
    throw InputError({"child process", 0, ""},
                     "cannot start '" + argv[0] + "': " + kSteps[failure.step] + where + " failed: " + std::strerror(failure.error));
  }
  return pid;
}

int ExitStatusOf(int wait_status) {
  if (WIFEXITED(wait_status)) return WEXITSTATUS(wait_status);
  if (WIFSIGNALED(wait_status)) return 128 + WTERMSIG(wait_status);
  return 255;
}

int WaitForExit(pid_t pid) {
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) throw InputError({"child process", 0, ""}, std::string("waitpid failed: ") + std::strerror(errno));
  }
  return ExitStatusOf(status);
}

}  // namespace aida
