#pragma once
// The figures and the report are drawn by Python scripts installed next to the granstiff binary;
// the Python that runs them is found, not assumed (docs/cli.md, "Python").
#include <filesystem>
#include <string>
#include <vector>

namespace granstiff {

// `name` in the granstiff binary's folder; `who` (e.g. "plot") prefixes the error when it is missing.
std::filesystem::path script_next_to_binary(const std::string& name, const std::string& who);

// $GRANSTIFF_PYTHON when set (and then only it), else the first of python3 on PATH and /usr/bin/python3
// that imports h5py, matplotlib and numpy. Throws naming every candidate tried and why it failed.
std::string find_python(const std::string& who);

// Runs `python script args...` and returns its exit status (or throws if it could not run or died).
int run_python(const std::string& python, const std::filesystem::path& script, const std::vector<std::string>& args,
               const std::string& who);

}  // namespace granstiff
