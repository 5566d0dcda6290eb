#include "sumo/straight_network.h"

#include <fcntl.h>
#include <fmt/core.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <vector>

#include "core/atomic_file.h"
#include "core/error.h"

extern char** environ;

namespace aida::sumo {
namespace fs = std::filesystem;

void RunNetconvert(const std::vector<std::string>& arguments, const fs::path& log) {
  std::vector<std::string> argv = {"netconvert"};
  argv.insert(argv.end(), arguments.begin(), arguments.end());
  std::vector<char*> args;
  for (std::string& a : argv) args.push_back(a.data());
  args.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, "netconvert", &actions, nullptr, args.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) throw InputError({"netconvert", 0, ""}, std::string("cannot start (is SUMO installed?): ") + std::strerror(rc));
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw InputError({"netconvert", 0, ""}, "failed: " + ReadWholeFile(log));
  }
}

fs::path BuildStraightNetwork(const fs::path& dir, const StraightNetworkSpec& spec) {
  if (spec.num_roads < 1 || spec.lanes < 1 || !(spec.length_m > 0)) {
    throw InputError({"straight network", 0, ""}, "needs at least one road and lane and a positive length");
  }
  fs::create_directories(dir);
  std::string nodes = "<nodes>\n", edges = "<edges>\n";
  for (int k = 0; k < spec.num_roads; ++k) {
    const double y = k * spec.spacing_m;
    nodes += fmt::format("  <node id=\"a{0}\" x=\"0\" y=\"{1}\"/>\n  <node id=\"b{0}\" x=\"{2}\" y=\"{1}\"/>\n", k, y, spec.length_m);
    edges += fmt::format("  <edge id=\"road{0}\" from=\"a{0}\" to=\"b{0}\" numLanes=\"{1}\" speed=\"{2}\"/>\n", k, spec.lanes,
                         spec.speed_limit_mps);
  }
  nodes += "</nodes>\n";
  edges += "</edges>\n";
  WriteFileAtomically(dir / "straight.nod.xml", [&](std::ostream& os) { os << nodes; });
  WriteFileAtomically(dir / "straight.edg.xml", [&](std::ostream& os) { os << edges; });
  const fs::path net = dir / "straight.net.xml", tmp = dir / "straight.net.xml.tmp";
  // Coordinates kept as written (no offset normalisation), so lane positions equal x.
  RunNetconvert({"--node-files", (dir / "straight.nod.xml").string(), "--edge-files", (dir / "straight.edg.xml").string(),
                 "--output-file", tmp.string(), "--offset.disable-normalization", "true", "--no-turnarounds", "true",
                 "--no-warnings", "true"},
                dir / "netconvert.log");
  fs::rename(tmp, net);
  return net;
}

}  // namespace aida::sumo
