#pragma once
// HDF5 checkpoints, laid out as H5MD 1.1 where H5MD has a place for the data, with the contact
// network in /contacts and the engine's exact state in /parameters/restart. docs/checkpoint.md
// is the one place the layout is documented.
#include <optional>
#include <stdexcept>
#include <string>

#include "libdem/contact/contact_law.hpp"
#include "libdem/engine/observables.hpp"
#include "libdem/core/state.hpp"

namespace dem {

inline constexpr int checkpoint_schema_version = 2;  // 2: star_index, elastic energy, inertial number, Phi0 fields

// A bad checkpoint: the message names the file, the field and the value.
struct CheckpointError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct CheckpointMeta {
  std::string scene_text;   // the scene as given (TOML)
  std::string scene_path;   // where it came from, for messages
  std::string label;        // e.g. "isotropic", "star-3", "restart"
  Material material;
  std::optional<StarPoint> star_point;
};

struct Checkpoint {
  State state;
  Observables observables;
  CheckpointMeta meta;
  int schema_version = 0;
  std::string creator_version, git_hash, build_flags;
};

// Validates the state (the same checks read_checkpoint applies: a state that could not be read
// back is never written) and writes it through write_file_atomically (atomic_file.hpp): a reader
// never sees a half-written file, and an existing file at `path` survives a failed write. Throws
// CheckpointError naming `path`.
void write_checkpoint(const std::string& path, const State& state, const Observables& observables,
                      const CheckpointMeta& meta);

// Reads and validates (schema version, dtypes, shapes, finite values, indices in range); the
// State comes from /parameters/restart only. Every failure is a CheckpointError whose message
// names the file and the HDF5 path of the offending field (docs/checkpoint.md lists the checks).
Checkpoint read_checkpoint(const std::string& path);

// Only the scene text a checkpoint was written by (/parameters/scene, schema checked): what a
// caller reusing a run's files compares against its own scene. Throws CheckpointError.
std::string read_checkpoint_scene(const std::string& path);

}  // namespace dem
