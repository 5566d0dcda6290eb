// Running SUMO's netconvert: the one place that starts it, for the lanelet2 converter and the test tracks.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace aida::sumo {

// Runs `argv` (argv[0] the netconvert program, searched on PATH) with stdout and stderr in `log`. Throws
// InputError naming `source` (field "netconvert") when it cannot start or exits non-zero, quoting its
// `Error` lines (its last lines when it printed none) and the log path.
void RunNetconvert(const std::vector<std::string>& argv, const std::filesystem::path& log, const std::string& source);

}  // namespace aida::sumo
