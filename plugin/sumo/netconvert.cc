#include "sumo/netconvert.h"

#include <algorithm>
#include <fstream>

#include "core/child_process.h"
#include "core/error.h"

namespace aida::sumo {
namespace {

namespace fs = std::filesystem;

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
  int status = 0;
  try {
    status = WaitForExit(SpawnWithLog(argv, log, /*append=*/false));
  } catch (const InputError& e) {
    throw InputError({source, 0, "netconvert"}, e.what());
  }
  if (status != 0) {
    throw InputError({source, 0, "netconvert"}, "netconvert failed (exit status " + std::to_string(status) + "): " + ErrorsOf(log) +
                                                    " (log: " + log.string() + ")");
  }
}

}  // namespace aida::sumo
