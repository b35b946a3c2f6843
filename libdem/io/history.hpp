#pragma once
// The history of observables along a run: one HDF5 file whose /observables group has the same
// H5MD layout as a checkpoint's, with one row per sample (docs/checkpoint.md, "History files").
// Rewritten whole and atomically (write_file_atomically) on every flush, so a reader or a crash
// never sees a half-written history.
#include <string>
#include <vector>

#include "libdem/io/checkpoint.hpp"
#include "libdem/engine/observables.hpp"

namespace dem {

inline constexpr int history_schema_version = 2;  // 2: elastic_energy, inertial_number

struct History {
  std::vector<Observables> rows;
  void append(const Observables& o) { rows.push_back(o); }
};

// Throws CheckpointError ("history PATH: ...") when the file cannot be written.
void write_history(const std::string& path, const History& history);
// Throws CheckpointError ("history PATH: /observables/q/value has 9 rows, expected 10 ...") on
// a missing, damaged or foreign file.
History read_history(const std::string& path);

}  // namespace dem
