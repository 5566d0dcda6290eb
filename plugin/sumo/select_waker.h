#pragma once
// Waking threads of this process that are blocked in select(), for SUMO 1.15's GUI close (Linux only:
// kernel thread ids and system calls from /proc/self/task, signals sent with tgkill).
//
// Why: libsumo::GUI::close stops the GUI thread's FOX event loop (FXApp::stop marks the running loop done)
// and then tells the thread to quit (GUIRunThread::prepareDestruction) and joins it. The thread runs
// `while (!quit) app->run();`. If it sees the stop before the quit (its loop checks for a stop after every
// event it handles), it starts a new loop that nobody stops, blocks in select() with no event or timer to
// come, and close waits forever. Measured: 2 of 21 GUI replays hung under xvfb;
// in the hung process the thread's quit flag is set and its loop is a new one, not marked done (gdb).
// What ends it: stop the loop again while the thread is blocked, then interrupt the select (FOX's event
// wait returns on EINTR and the loop sees the stop); once the quit flag is set the thread then exits.
#include <sys/types.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace aida::sumo {

// This process's threads now (kernel thread ids), ascending. Empty if /proc is not mounted.
std::vector<pid_t> ThreadIds();

// `after` without the ids also in `before` (both ascending, as ThreadIds returns them).
std::vector<pid_t> NewThreads(const std::vector<pid_t>& before, const std::vector<pid_t>& after);

// Whether thread `thread` of this process is blocked in select() or pselect() now (false if it has exited).
bool BlockedInSelect(pid_t thread);

// While alive, every `period` (the first time after `first_after`): for each of `threads` blocked in
// select(), calls `before_wake` and then sends the thread a signal whose handler does nothing, so that its
// select fails with EINTR. The signal is SIGURG with SA_RESTART: nothing else in the process uses it, its
// default action is to ignore it (it can never end the process), and it restarts other interrupted calls.
// Destruction stops the rounds and joins the waker's thread.
class SelectWaker {
 public:
  SelectWaker(std::vector<pid_t> threads, std::chrono::milliseconds first_after, std::chrono::milliseconds period,
              std::function<void()> before_wake);
  ~SelectWaker();
  SelectWaker(const SelectWaker&) = delete;
  SelectWaker& operator=(const SelectWaker&) = delete;

  long wakes() const { return wakes_.load(); }  // signals sent so far

 private:
  void Run(std::chrono::milliseconds first_after, std::chrono::milliseconds period);

  const std::vector<pid_t> threads_;
  const std::function<void()> before_wake_;
  std::mutex mutex_;
  std::condition_variable stop_requested_;
  bool stop_ = false;
  std::atomic<long> wakes_{0};
  std::thread waker_;
};

}  // namespace aida::sumo
