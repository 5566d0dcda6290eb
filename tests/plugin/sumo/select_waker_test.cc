// SelectWaker against the kernel's own behaviour: a select() blocked with nothing to come fails with EINTR
// once the waker finds it (after calling its hook, as sumo-gui's close needs), a thread blocked elsewhere is
// left alone, and the thread lists see threads come and go.
#include <gtest/gtest.h>
#include <sys/select.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <future>
#include <thread>

#include "sumo/select_waker.h"

namespace aida::sumo {
namespace {

using std::chrono::milliseconds;

// Long enough that a select ending by its timeout instead of the signal is an unambiguous failure.
constexpr long kSelectTimeout_s = 60;

struct Pipe {
  int read_end = -1, write_end = -1;
  Pipe() {
    int fds[2];
    EXPECT_EQ(::pipe(fds), 0);
    read_end = fds[0];
    write_end = fds[1];
  }
  ~Pipe() {
    ::close(read_end);
    ::close(write_end);
  }
};

// Polls `condition` every millisecond for up to 10 s (a thread needs a moment to block or to be released).
template <typename F>
bool Eventually(F condition) {
  for (int i = 0; i < 10000; ++i) {
    if (condition()) return true;
    std::this_thread::sleep_for(milliseconds(1));
  }
  return false;
}

bool Listed(pid_t thread) {
  const std::vector<pid_t> ids = ThreadIds();
  return std::binary_search(ids.begin(), ids.end(), thread);
}

// A thread blocked in select() on a pipe nothing is written to; result and errno once it returns.
struct SelectingThread {
  Pipe pipe;
  std::promise<pid_t> id;
  int result = 0, error = 0;
  std::thread thread{[this] {
    id.set_value(::gettid());
    fd_set read_set;
    FD_ZERO(&read_set);
    FD_SET(pipe.read_end, &read_set);
    timeval timeout{kSelectTimeout_s, 0};
    result = ::select(pipe.read_end + 1, &read_set, nullptr, nullptr, &timeout);
    error = errno;
  }};
};

TEST(ThreadIds, ListTheCallingThreadAndSeeOthersComeAndGo) {
  const std::vector<pid_t> before = ThreadIds();
  EXPECT_TRUE(std::is_sorted(before.begin(), before.end()));
  EXPECT_TRUE(Listed(::gettid()));
  std::promise<pid_t> id;
  std::promise<void> release;
  std::thread other([&] {
    id.set_value(::gettid());
    release.get_future().wait();
  });
  const pid_t other_id = id.get_future().get();
  EXPECT_EQ(NewThreads(before, ThreadIds()), std::vector<pid_t>{other_id});
  release.set_value();
  other.join();
  EXPECT_TRUE(Eventually([&] { return !Listed(other_id); }));  // the kernel releases it shortly after the join
}

TEST(BlockedInSelect, TellsASelectFromARead) {
  SelectingThread selecting;
  const pid_t selector = selecting.id.get_future().get();
  EXPECT_TRUE(Eventually([&] { return BlockedInSelect(selector); }));
  Pipe pipe;
  std::promise<pid_t> id;
  std::thread reader([&] {
    id.set_value(::gettid());
    char byte;
    EXPECT_EQ(::read(pipe.read_end, &byte, 1), 1);
  });
  const pid_t reading = id.get_future().get();
  std::this_thread::sleep_for(milliseconds(20));
  EXPECT_FALSE(BlockedInSelect(reading));
  EXPECT_FALSE(BlockedInSelect(::gettid()));  // running
  ASSERT_EQ(::write(pipe.write_end, "x", 1), 1);
  reader.join();
  ASSERT_EQ(::write(selecting.pipe.write_end, "x", 1), 1);  // ends the select
  selecting.thread.join();
  EXPECT_EQ(selecting.result, 1);
}

TEST(SelectWaker, ABlockedSelectHasTheHookCalledAndFailsWithEintr) {
  SelectingThread selecting;
  std::atomic<int> hook_calls{0};
  {
    const SelectWaker waker({selecting.id.get_future().get()}, milliseconds(10), milliseconds(10), [&] { ++hook_calls; });
    selecting.thread.join();
    // The select returns as the signal arrives, which can be before the waker has counted it.
    EXPECT_TRUE(Eventually([&] { return waker.wakes() >= 1; }));
    EXPECT_EQ(hook_calls.load(), waker.wakes());  // the hook runs before every wake
  }
  EXPECT_EQ(selecting.result, -1);
  EXPECT_EQ(selecting.error, EINTR);
}

TEST(SelectWaker, AThreadBlockedElsewhereOrGoneIsLeftAlone) {
  Pipe pipe;
  std::promise<pid_t> reader_id, gone_id;
  ssize_t got = 0;
  std::thread reader([&] {
    reader_id.set_value(::gettid());
    char byte;
    got = ::read(pipe.read_end, &byte, 1);
  });
  std::thread finished([&] { gone_id.set_value(::gettid()); });
  const pid_t gone = gone_id.get_future().get();
  finished.join();
  ASSERT_TRUE(Eventually([&] { return !Listed(gone); }));
  std::atomic<int> hook_calls{0};
  {
    const SelectWaker waker({reader_id.get_future().get(), gone}, milliseconds(0), milliseconds(2), [&] { ++hook_calls; });
    std::this_thread::sleep_for(milliseconds(50));  // some 25 rounds
    EXPECT_EQ(waker.wakes(), 0);
  }
  EXPECT_EQ(hook_calls.load(), 0);
  ASSERT_EQ(::write(pipe.write_end, "x", 1), 1);
  reader.join();
  EXPECT_EQ(got, 1);
}

}  // namespace
}  // namespace aida::sumo
