// The engine step's thread team (libdem/parallel/team.hpp): every share runs once, on its own thread,
// concurrently; a busy team runs a second caller's job on that caller; sleeping workers wake.
#include <gtest/gtest.h>
#include <omp.h>

#include <atomic>
#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

#include <sys/wait.h>
#include <unistd.h>

#include "libdem/parallel/cpu_use.hpp"
#include "libdem/parallel/team.hpp"

using namespace dem;

TEST(Team, StaticShareIsOpenMPsStaticSchedule) {
  // What OpenMP's schedule(static) gives each thread, asked of OpenMP itself: the team's loops
  // keep the particles each thread had under OpenMP (and the sweep's blocks stay with them).
  for (int threads = 1; threads <= 4; ++threads)
    for (std::int64_t count = 0; count <= 41; ++count) {
      std::vector<int> owner(static_cast<std::size_t>(count), -1);
      int team = 0;
#pragma omp parallel num_threads(threads)
      {
#pragma omp single
        team = omp_get_num_threads();
#pragma omp for schedule(static)
        for (std::int64_t i = 0; i < count; ++i) owner[static_cast<std::size_t>(i)] = omp_get_thread_num();
      }
      ASSERT_EQ(team, threads);
      for (int t = 0; t < threads; ++t) {
        const auto [begin, end] = static_share(count, t, threads);
        for (std::int64_t i = 0; i < count; ++i)
          EXPECT_EQ(owner[static_cast<std::size_t>(i)] == t, i >= begin && i < end)
              << "count " << count << ", thread " << t << " of " << threads << ", item " << i;
      }
    }
}

TEST(Team, EveryShareRunsOnceOnItsOwnThreadAtTheSameTime) {
  for (int threads : {2, 3, 2}) {
    std::atomic<int> arrived{0};
    std::vector<int> runs(static_cast<std::size_t>(threads), 0);
    std::vector<std::thread::id> on(static_cast<std::size_t>(threads));
    std::vector<bool> met(static_cast<std::size_t>(threads), false);
    on_team(threads, [&](int t, int n) {
      ASSERT_EQ(n, threads);
      ++runs[static_cast<std::size_t>(t)];
      on[static_cast<std::size_t>(t)] = std::this_thread::get_id();
      // Every share waits here for all the others: only threads running side by side meet
      // (a team that ran the shares one after the other would time out, not hang).
      arrived.fetch_add(1);
      const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(10);
      while (arrived.load() < threads && std::chrono::steady_clock::now() < until) std::this_thread::yield();
      met[static_cast<std::size_t>(t)] = arrived.load() == threads;
    });
    EXPECT_EQ(on[0], std::this_thread::get_id()) << "share 0 is the caller's";
    for (int t = 0; t < threads; ++t) {
      EXPECT_EQ(runs[static_cast<std::size_t>(t)], 1) << "share " << t;
      EXPECT_TRUE(met[static_cast<std::size_t>(t)]) << "share " << t << " ran alone";
      for (int u = 0; u < t; ++u) EXPECT_NE(on[static_cast<std::size_t>(t)], on[static_cast<std::size_t>(u)]);
    }
  }
}

TEST(Team, ABusyTeamRunsAnotherCallersJobOnThatCaller) {
  std::vector<std::pair<int, std::thread::id>> inner;
  std::mutex m;
  on_team(2, [&](int t, int) {
    if (t != 0) return;
    on_team(2, [&](int u, int) {  // the team is busy with the outer job
      std::lock_guard lock(m);
      inner.emplace_back(u, std::this_thread::get_id());
    });
  });
  ASSERT_EQ(inner.size(), 2u);
  EXPECT_EQ(inner[0].first, 0);
  EXPECT_EQ(inner[1].first, 1);
  EXPECT_EQ(inner[0].second, std::this_thread::get_id());
  EXPECT_EQ(inner[1].second, std::this_thread::get_id());
}

TEST(Team, WorkersAsleepAfterALongPauseStillTakeTheirShare) {
  for (int round = 0; round < 3; ++round) {
    std::this_thread::sleep_for(std::chrono::milliseconds(20));  // far beyond any spin
    std::atomic<int> sum{0};
    on_team(2, [&](int t, int) { sum.fetch_add(t + 1); });
    EXPECT_EQ(sum.load(), 3);
  }
}

TEST(Team, SharedItemsGiveEveryItemOnceAndASlowThreadFewer) {
  constexpr std::int64_t count = 400;
  SharedItems items = SharedItems::even(count, 2);
  std::vector<int> taken_by(count, -1);
  std::atomic<int> collisions{0};
  std::int64_t taken[2] = {0, 0};
  on_team(2, [&](int t, int) {
    for (std::int64_t i; (i = items.next(t)) >= 0;) {
      if (taken_by[static_cast<std::size_t>(i)] != -1) collisions.fetch_add(1);
      taken_by[static_cast<std::size_t>(i)] = t;
      ++taken[t];
      // Thread 1 is the slow core: 200 us an item against 20 us.
      if (t == 1) std::this_thread::sleep_for(std::chrono::microseconds(200));
      else for (const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(20); std::chrono::steady_clock::now() < until;) {}
    }
  });
  EXPECT_EQ(collisions.load(), 0);
  for (std::int64_t i = 0; i < count; ++i) EXPECT_NE(taken_by[static_cast<std::size_t>(i)], -1) << "item " << i;
  EXPECT_EQ(taken[0] + taken[1], count);
  EXPECT_GT(taken[0], count * 3 / 4) << "the fast thread took over the slow one's run";
  EXPECT_EQ(taken_by[0], 0) << "thread 0 starts on its own run";
  // Alone, a thread takes its own run in order, then the next threads' runs from their backs
  // (runs 0-1, 2-3, 4).
  SharedItems alone = SharedItems::even(5, 3);
  for (std::int64_t expect : {2, 3, 4, 1, 0}) EXPECT_EQ(alone.next(1), expect);
  EXPECT_EQ(alone.next(0), -1);
  // A thief takes the last items of a run while its owner goes on from the front.
  SharedItems two = SharedItems::even(6, 2);  // runs 0-2, 3-5
  EXPECT_EQ(two.next(1), 3);
  EXPECT_EQ(two.next(0), 0);
  EXPECT_EQ(two.next(1), 4);
  EXPECT_EQ(two.next(1), 5);
  EXPECT_EQ(two.next(1), 2);  // thread 0's last
  EXPECT_EQ(two.next(0), 1);
  EXPECT_EQ(two.next(0), -1);
  EXPECT_EQ(two.next(1), -1);
}

TEST(Team, AForkedChildRunsEveryShareItself) {
  std::atomic<int> sum{0};
  on_team(2, [&](int t, int) { sum.fetch_add(t + 1); });  // the workers exist in the parent
  ASSERT_EQ(sum.load(), 3);
  const pid_t pid = fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    // The child has no workers: both shares on this thread, or a hang (the parent's timeout).
    alarm(20);
    const std::thread::id self = std::this_thread::get_id();
    int ran = 0, elsewhere = 0;
    on_team(2, [&](int, int) {
      ++ran;
      if (std::this_thread::get_id() != self) ++elsewhere;
    });
    _exit(ran == 2 && elsewhere == 0 ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status)) << "the child hung or crashed (signal " << (WIFSIGNALED(status) ? WTERMSIG(status) : 0) << ")";
  EXPECT_EQ(WEXITSTATUS(status), 0);
}

TEST(Team, RecentCpuUseSeesAnIdleProcessAndABusyOne) {
  // What decides whether a long wait puts the team to sleep (team.cpp): the process's CPU time
  // over its threads' wall time in the last 10-20 ms.
  using Clock = RecentCpuUse::Clock;
  using namespace std::chrono_literals;
  RecentCpuUse use;
  EXPECT_LT(use.share(Clock::now(), 1), 0.5);  // no window yet: counted as busy elsewhere
  use.sample(Clock::now());
  for (const auto end = Clock::now() + 40ms; Clock::now() < end;) {
  }
  use.sample(Clock::now());  // the window: the 40 ms of one thread spinning
  const double busy = use.share(Clock::now(), 1);
  EXPECT_GT(busy, 0.3);  // (loose: other tests may share the cores)
  EXPECT_LE(use.share(Clock::now(), 2), 0.5 * busy + 0.05);  // one core of two
  std::this_thread::sleep_for(40ms);
  use.sample(Clock::now());  // the window: the 40 ms asleep
  EXPECT_LT(use.share(Clock::now(), 1), 0.2);
}
