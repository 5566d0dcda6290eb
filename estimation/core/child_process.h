// Starting programs as child processes with their output in a log file: the one place that does it (the
// paper's job pool, netconvert).
#pragma once

#include <sys/types.h>

#include <filesystem>
#include <string>
#include <vector>

namespace aida {

// Starts `argv` (argv[0] a path, or a name searched on PATH) with stdout and stderr written to `log`
// (appended or truncated); returns the pid. Throws InputError naming argv[0] when it cannot start (not
// found, or the log cannot be opened). The child is killed (SIGKILL, PR_SET_PDEATHSIG) when the thread that
// started it ends, and so when this process dies, even by SIGKILL: no orphan goes on writing into outputs
// a rerun is about to produce. Its outputs are atomic, so what it leaves is whole files and temporary files
// of a dead pid, which RemoveStaleTemporaryFiles removes.
pid_t SpawnWithLog(const std::vector<std::string>& argv, const std::filesystem::path& log, bool append);

// The exit code of a waitpid status, or 128 + signal when a signal ended the child.
int ExitStatusOf(int wait_status);

// Waits for `pid` (retrying on EINTR) and returns ExitStatusOf its status.
int WaitForExit(pid_t pid);

}  // namespace aida
