#include "apps/python_script.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <stdexcept>

namespace granstiff {

namespace fs = std::filesystem;

namespace {

// Runs argv with stdout and stderr silenced or not; the exit status, or -1 if it could not run or died.
int run(const std::vector<std::string>& args, bool quiet) {
  std::fflush(stdout);
  std::fflush(stderr);
  const pid_t pid = ::fork();
  if (pid < 0) return -1;
  if (pid == 0) {
    if (quiet) {
      std::FILE* null = std::fopen("/dev/null", "w");
      if (null) ::dup2(fileno(null), 1), ::dup2(fileno(null), 2);
    }
    std::vector<char*> argv;
    for (const auto& a : args) argv.push_back(const_cast<char*>(a.c_str()));
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  int status = 0;
  if (::waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

std::string on_path(const std::string& program) {
  const char* path = std::getenv("PATH");
  std::istringstream dirs(path ? path : "");
  for (std::string dir; std::getline(dirs, dir, ':');) {
    const fs::path p = fs::path(dir.empty() ? "." : dir) / program;
    if (::access(p.c_str(), X_OK) == 0) return p.string();
  }
  return "";
}

}  // namespace

fs::path script_next_to_binary(const std::string& name, const std::string& who) {
  const fs::path script = fs::read_symlink("/proc/self/exe").parent_path() / name;
  if (!fs::exists(script))
    throw std::runtime_error(who + ": the script " + script.string() + " is missing (rebuild or reinstall granstiff)");
  return script;
}

std::string find_python(const std::string& who) {
  std::vector<std::pair<std::string, std::string>> candidates;  // (path, where it came from)
  if (const char* env = std::getenv("GRANSTIFF_PYTHON"); env && *env) {
    candidates.emplace_back(env, "GRANSTIFF_PYTHON");  // the user's choice: no other is tried
  } else {
    if (std::string p = on_path("python3"); !p.empty()) candidates.emplace_back(p, "python3 on PATH");
    if (candidates.empty() || candidates.front().first != "/usr/bin/python3")
      candidates.emplace_back("/usr/bin/python3", "the system's");
  }
  std::string tried;  // "; PATH (origin): why", per candidate
  for (const auto& [python, origin] : candidates) {
    if (::access(python.c_str(), X_OK) != 0) {
      tried += "; " + python + " (" + origin + "): not an executable";
      continue;
    }
    if (run({python, "-c", "import h5py, matplotlib, numpy"}, true) == 0) return python;
    tried += "; " + python + " (" + origin + "): cannot import h5py, matplotlib and numpy";
  }
  throw std::runtime_error(who + ": no Python with h5py, matplotlib and numpy: tried " + tried.substr(2) +
                           " (install python3-h5py python3-matplotlib python3-numpy: scripts/setup, or set "
                           "GRANSTIFF_PYTHON to a Python that has them)");
}

int run_python(const std::string& python, const fs::path& script, const std::vector<std::string>& args,
               const std::string& who) {
  std::vector<std::string> argv = {python, script.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const int status = run(argv, false);
  if (status < 0) throw std::runtime_error(who + ": " + python + " " + script.string() + " could not run or died");
  return status;
}

}  // namespace granstiff
