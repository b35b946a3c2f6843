// kill -9 at random moments, then `granstiff simulate --resume`, until the run finishes: the
// star-point checkpoints are bitwise identical in their physical arrays to an uninterrupted
// run's, and no temporary file is left behind.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "libdem/io/checkpoint.hpp"
#include "tests/dem/engine_helpers.hpp"

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

namespace {

const std::string granstiff = std::string(GRANSTIFF_BINARY_DIR) + "/bin/granstiff";
const std::string scene = std::string(GRANSTIFF_SOURCE_DIR) + "/tests/cli/tiny_triaxial.toml";

fs::path scratch(const std::string& name) {
  const fs::path p = fs::path(GRANSTIFF_BINARY_DIR) / "test-scratch" / (name + "-" + std::to_string(getpid()));
  fs::remove_all(p);
  return p;
}

// The children's stderr, shown when a run fails.
const std::string child_log = (fs::path(GRANSTIFF_BINARY_DIR) / "test-scratch" /
                               ("kill-resume-" + std::to_string(getpid()) + ".log")).string();

std::string log_text() {
  std::string text;
  if (FILE* f = std::fopen(child_log.c_str(), "r")) {
    char buf[4096];
    for (std::size_t n; (n = std::fread(buf, 1, sizeof buf, f)) > 0;) text.append(buf, n);
    std::fclose(f);
  }
  return text;
}

pid_t spawn(const std::vector<std::string>& args) {
  std::fflush(stdout);  // else the child inherits, and prints again, what is still buffered
  const pid_t pid = fork();
  if (pid == 0) {
    std::freopen("/dev/null", "w", stdout);
    std::freopen(child_log.c_str(), "a", stderr);
    setenv("OMP_NUM_THREADS", "1", 1);
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

// Runs to the end; the exit status.
int run(const std::vector<std::string>& args) {
  int status = 0;
  waitpid(spawn(args), &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Runs for `delay` and kills it with SIGKILL; true if it had finished on its own before.
bool run_and_kill(const std::vector<std::string>& args, std::chrono::microseconds delay) {
  const pid_t pid = spawn(args);
  std::this_thread::sleep_for(delay);
  int status = 0;
  if (waitpid(pid, &status, WNOHANG) == pid) {
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << log_text();
    return true;
  }
  kill(pid, SIGKILL);
  waitpid(pid, &status, 0);
  return false;
}

}  // namespace

TEST(KillResume, StarPointsBitwiseIdenticalToAnUninterruptedRun) {
  const fs::path straight = scratch("kill-straight"), killed = scratch("kill-killed");
  const auto t0 = Clock::now();
  fs::create_directories(straight.parent_path());
  fs::remove(child_log);
  ASSERT_EQ(run({granstiff, "simulate", scene, "--out", straight.string()}), 0) << log_text();
  const auto whole = std::chrono::duration_cast<std::chrono::microseconds>(Clock::now() - t0);
  std::vector<fs::path> stars;
  for (const auto& e : fs::directory_iterator(straight))
    if (e.path().filename().string().rfind("star-", 0) == 0) stars.push_back(e.path().filename());
  ASSERT_EQ(stars.size(), 3u);

  // Kills at random moments over the whole run (the first one may land before any restart
  // checkpoint exists, or in the middle of writing one); the seed is printed to reproduce.
  const unsigned seed = std::random_device{}();
  std::printf("  uninterrupted run %.2f s; kill seed %u\n", whole.count() * 1e-6, seed);
  std::mt19937 rng(seed);
  // A run that finishes before its second kill (the machine got faster than during the
  // uninterrupted run) is done again from scratch with shorter delays.
  int kills = 0;
  for (long longest = whole.count() / 3; kills < 2 && longest >= 2000; longest /= 2) {
    fs::remove_all(killed);
    kills = 0;
    std::uniform_int_distribution<long> when(1000, longest);
    bool finished = run_and_kill({granstiff, "simulate", scene, "--out", killed.string()}, std::chrono::microseconds(when(rng)));
    kills += !finished;
    while (!finished && kills < 8) {
      // A kill within the first milliseconds can land before the run directory exists; --resume
      // then refuses it ("no such run directory"), and the user starts the run again.
      const bool started = fs::exists(killed);
      finished = run_and_kill({granstiff, "simulate", scene, started ? "--resume" : "--out", killed.string()},
                              std::chrono::microseconds(when(rng)));
      kills += !finished;
    }
    if (!finished) ASSERT_EQ(run({granstiff, "simulate", scene, "--resume", killed.string()}), 0) << log_text();
  }
  std::printf("  killed %d times, then finished\n", kills);
  EXPECT_GE(kills, 2);

  for (const auto& name : stars) {
    SCOPED_TRACE(name.string());
    ASSERT_TRUE(fs::exists(killed / name));
    const dem::Checkpoint a = dem::read_checkpoint((straight / name).string());
    const dem::Checkpoint b = dem::read_checkpoint((killed / name).string());
    dem::expect_bitwise_equal(a.state, b.state);
    EXPECT_TRUE(dem::same_bits(a.state.history.normal, b.state.history.normal));
    EXPECT_TRUE(dem::same_bits(a.state.history.sliding, b.state.history.sliding));
    ASSERT_TRUE(a.meta.star_point && b.meta.star_point);
    EXPECT_EQ(a.meta.star_point->gamma, b.meta.star_point->gamma);
    EXPECT_EQ(a.observables.q, b.observables.q);
  }
  for (const auto& e : fs::directory_iterator(killed))
    EXPECT_TRUE(e.path().filename().string().find(".tmp") == std::string::npos &&
                e.path().filename().string().find("granstiff-tmp") == std::string::npos)
        << e.path();
  if (!HasFailure()) fs::remove_all(killed), fs::remove_all(straight), fs::remove(child_log);
}
