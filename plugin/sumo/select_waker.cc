#include "sumo/select_waker.h"

#include <dirent.h>
#include <signal.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>
#include <utility>

namespace aida::sumo {
namespace {

constexpr int kWakeSignal = SIGURG;

void DoNothing(int) {}

// Once per process: the wake signal gets a handler (an ignored signal would not interrupt anything).
void InstallWakeHandler() {
  static std::once_flag installed;
  std::call_once(installed, [] {
    struct sigaction action {};
    action.sa_handler = DoNothing;
    action.sa_flags = SA_RESTART;
    sigemptyset(&action.sa_mask);
    ::sigaction(kWakeSignal, &action, nullptr);
  });
}

}  // namespace

std::vector<pid_t> ThreadIds() {
  std::vector<pid_t> ids;
  DIR* dir = ::opendir("/proc/self/task");
  if (dir == nullptr) return ids;
  while (const dirent* entry = ::readdir(dir)) {
    char* end = nullptr;
    const long id = std::strtol(entry->d_name, &end, 10);
    if (end != entry->d_name && *end == '\0' && id > 0) ids.push_back(static_cast<pid_t>(id));
  }
  ::closedir(dir);
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::vector<pid_t> NewThreads(const std::vector<pid_t>& before, const std::vector<pid_t>& after) {
  std::vector<pid_t> added;
  std::set_difference(after.begin(), after.end(), before.begin(), before.end(), std::back_inserter(added));
  return added;
}

bool BlockedInSelect(pid_t thread) {
  // The file holds the number of the system call the thread is blocked in, then its arguments, or
  // "running" (proc(5)).
  std::ifstream in("/proc/self/task/" + std::to_string(thread) + "/syscall");
  long number = -1;
  if (!(in >> number)) return false;
  return number == SYS_select || number == SYS_pselect6;
}

SelectWaker::SelectWaker(std::vector<pid_t> threads, std::chrono::milliseconds first_after,
                         std::chrono::milliseconds period, std::function<void()> before_wake)
    : threads_(std::move(threads)), before_wake_(std::move(before_wake)) {
  InstallWakeHandler();
  waker_ = std::thread([this, first_after, period] { Run(first_after, period); });
}

SelectWaker::~SelectWaker() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_ = true;
  }
  stop_requested_.notify_one();
  waker_.join();
}

void SelectWaker::Run(std::chrono::milliseconds first_after, std::chrono::milliseconds period) {
  const pid_t process = ::getpid();
  std::unique_lock<std::mutex> lock(mutex_);
  std::chrono::milliseconds wait = first_after;
  while (!stop_requested_.wait_for(lock, wait, [this] { return stop_; })) {
    for (const pid_t thread : threads_) {
      if (!BlockedInSelect(thread)) continue;
      before_wake_();
      if (::syscall(SYS_tgkill, process, thread, kWakeSignal) == 0) ++wakes_;
    }
    wait = period;
  }
}

}  // namespace aida::sumo
