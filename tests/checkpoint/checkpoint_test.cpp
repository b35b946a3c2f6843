// Checkpoint round trips (bitwise), atomic writes, and refusal of bad files with messages that
// name the file and the field.
#include "libdem/io/checkpoint.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <random>

#include "libdem/io/h5_util.hpp"
#include "tests/checkpoint/sample_state.hpp"

namespace {

namespace fs = std::filesystem;
using granstiff_test::make_sample;
using granstiff_test::Sample;
using testing::HasSubstr;

// memcmp, not ==: the restart must reproduce every bit (and NaN != NaN would hide nothing).
template <class T>
void expect_bitwise(const std::vector<T>& a, const std::vector<T>& b, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  if (!a.empty()) {
    EXPECT_EQ(0, std::memcmp(a.data(), b.data(), a.size() * sizeof(T))) << what;
  }
}
template <class T>
void expect_bitwise(const T& a, const T& b, const char* what) {
  EXPECT_EQ(0, std::memcmp(&a, &b, sizeof(T))) << what;
}

void expect_same_state(const dem::State& a, const dem::State& b) {
  const auto& p = a.particles;
  const auto& q = b.particles;
  expect_bitwise(p.position, q.position, "position");
  expect_bitwise(p.image, q.image, "image");
  expect_bitwise(p.velocity, q.velocity, "velocity");
  expect_bitwise(p.angular_velocity, q.angular_velocity, "angular_velocity");
  expect_bitwise(p.radius, q.radius, "radius");
  expect_bitwise(p.mass, q.mass, "mass");
  expect_bitwise(p.inertia, q.inertia, "inertia");
  expect_bitwise(p.id, q.id, "id");
  expect_bitwise(p.force, q.force, "force");
  expect_bitwise(p.torque, q.torque, "torque");
  expect_bitwise(a.cell.H, b.cell.H, "cell");
  expect_bitwise(a.reference_cell, b.reference_cell, "reference_cell");
  expect_bitwise(a.strain, b.strain, "strain");
  expect_bitwise(a.pairs.first, b.pairs.first, "pairs.first");
  expect_bitwise(a.pairs.second, b.pairs.second, "pairs.second");
  expect_bitwise(a.pairs.shift, b.pairs.shift, "pairs.shift");
  expect_bitwise(a.pairs.position_at_build, b.pairs.position_at_build, "position_at_build");
  expect_bitwise(a.pairs.cell_at_build, b.pairs.cell_at_build, "cell_at_build");
  expect_bitwise(a.pairs.skin, b.pairs.skin, "skin");
  expect_bitwise(a.pairs.max_radius, b.pairs.max_radius, "max_radius");
  expect_bitwise(a.pairs.adjacency_offset, b.pairs.adjacency_offset, "adjacency_offset");
  expect_bitwise(a.pairs.adjacency, b.pairs.adjacency, "adjacency");
  expect_bitwise(a.history.tangential_force, b.history.tangential_force, "history.f_T");
  expect_bitwise(a.history.normal, b.history.normal, "history.normal");
  expect_bitwise(a.history.sliding, b.history.sliding, "history.sliding");
  expect_bitwise(a.pair_forces.force, b.pair_forces.force, "pair_forces.force");
  expect_bitwise(a.pair_forces.normal, b.pair_forces.normal, "pair_forces.normal");
  expect_bitwise(a.pair_forces.normal_force, b.pair_forces.normal_force, "normal_force");
  expect_bitwise(a.pair_forces.overlap, b.pair_forces.overlap, "overlap");
  expect_bitwise(a.pair_forces.distance, b.pair_forces.distance, "distance");
  expect_bitwise(a.servo.strain_rate, b.servo.strain_rate, "strain_rate");
  expect_bitwise(a.friction, b.friction, "friction");
  expect_bitwise(a.time_step, b.time_step, "time_step");
  expect_bitwise(a.fire.alpha, b.fire.alpha, "fire.alpha");
  expect_bitwise(a.fire.step_factor, b.fire.step_factor, "fire.step_factor");
  EXPECT_EQ(a.fire.downhill_steps, b.fire.downhill_steps);
  EXPECT_EQ(a.servo.mode, b.servo.mode);
  expect_bitwise(a.time, b.time, "time");
  EXPECT_EQ(a.step, b.step);
  EXPECT_EQ(a.stage_index, b.stage_index);
  EXPECT_EQ(a.stage_step, b.stage_step);
  EXPECT_EQ(a.rng_state, b.rng_state);
}

void expect_same_observables(const dem::Observables& a, const dem::Observables& b) {
  // Observables is a plain aggregate of int64, double and Mat3 without padding holes that
  // differ between copies; compare field by field anyway so a failure names the field.
  EXPECT_EQ(a.step, b.step);
  expect_bitwise(a.time, b.time, "time");
  expect_bitwise(a.stress, b.stress, "stress");
  expect_bitwise(a.stress_normal, b.stress_normal, "stress_normal");
  expect_bitwise(a.stress_tangential, b.stress_tangential, "stress_tangential");
  expect_bitwise(a.pressure, b.pressure, "pressure");
  expect_bitwise(a.q, b.q, "q");
  expect_bitwise(a.q_normal, b.q_normal, "q_normal");
  expect_bitwise(a.q_tangential, b.q_tangential, "q_tangential");
  expect_bitwise(a.strain, b.strain, "strain");
  expect_bitwise(a.volume_strain, b.volume_strain, "volume_strain");
  expect_bitwise(a.shear_strain, b.shear_strain, "shear_strain");
  expect_bitwise(a.solid_fraction, b.solid_fraction, "solid_fraction");
  EXPECT_EQ(a.n_contacts, b.n_contacts);
  EXPECT_EQ(a.n_rattlers, b.n_rattlers);
  expect_bitwise(a.coordination, b.coordination, "coordination");
  expect_bitwise(a.coordination_no_rattlers, b.coordination_no_rattlers, "coord_no_rattlers");
  expect_bitwise(a.sliding_fraction, b.sliding_fraction, "sliding_fraction");
  expect_bitwise(a.fabric, b.fabric, "fabric");
  expect_bitwise(a.unbalanced_force_ratio, b.unbalanced_force_ratio, "unbalanced_force_ratio");
  expect_bitwise(a.kinetic_energy, b.kinetic_energy, "kinetic_energy");
}

class CheckpointTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("granstiff-checkpoint-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string file(const std::string& name) const { return (dir_ / name).string(); }

  std::vector<std::string> temp_files() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_))
      if (const std::string n = e.path().filename().string();
          n.find(".tmp") != std::string::npos || n.find("granstiff-tmp") != std::string::npos)
        out.push_back(e.path().string());
    return out;
  }

  // A valid checkpoint, then `edit` applied to it through the raw HDF5 API.
  template <class Edit>
  std::string edited(Edit edit) {
    const std::string path = file("edited.h5");
    const Sample s = make_sample(true);
    dem::write_checkpoint(path, s.state, s.observables, s.meta);
    dem::h5::silence_errors();
    dem::h5::Id f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    EXPECT_GE(f.get(), 0);
    edit(f.get());
    // Sealed again, as a writer of such a file would: what is tested is the check of the
    // content, past the checksums (an edit that makes a dataset unreadable stays unsealed).
    try {
      dem::h5::seal_datasets(dem::h5::open_group(f.get(), "/parameters/restart"));
    } catch (const dem::h5::Error&) {
    }
    return path;
  }

  // The message must name the file and the field: that is the whole point of the checks.
  void expect_refused(const std::string& path, const std::vector<std::string>& parts) {
    try {
      dem::read_checkpoint(path);
      ADD_FAILURE() << "read_checkpoint accepted " << path;
    } catch (const dem::CheckpointError& e) {
      std::cout << "  refused: " << e.what() << "\n";  // the message is the product: show it
      EXPECT_THAT(e.what(), HasSubstr(path));
      for (const auto& part : parts) EXPECT_THAT(e.what(), HasSubstr(part));
    }
  }

  fs::path dir_;
};

// Replaces a dataset by one of another shape or type (as a foreign or older writer might).
void replace(hid_t f, const std::string& path, hid_t type, const void* data,
             const std::vector<hsize_t>& dims) {
  ASSERT_GE(H5Ldelete(f, path.c_str(), H5P_DEFAULT), 0);
  dem::h5::write_dataset(f, path, type, data, dims, "");
}

template <class T>
void overwrite(hid_t f, const std::string& path, hid_t type, const std::vector<T>& data) {
  dem::h5::Id ds(H5Dopen2(f, path.c_str(), H5P_DEFAULT), H5Dclose);
  ASSERT_GE(ds.get(), 0);
  ASSERT_GE(H5Dwrite(ds, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data.data()), 0);
}

void set_schema_version(hid_t f, std::int64_t v) {
  ASSERT_GE(H5Adelete(f, "granstiff_schema_version"), 0);
  dem::h5::write_attr_int64(f, "granstiff_schema_version", v);
}

std::string read_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// ---- round trips ------------------------------------------------------------------------------

TEST_F(CheckpointTest, RoundTripIsBitwise) {
  const Sample s = make_sample(true);
  const std::string path = file("star-3.h5");
  dem::write_checkpoint(path, s.state, s.observables, s.meta);
  const dem::Checkpoint c = dem::read_checkpoint(path);
  expect_same_state(s.state, c.state);
  expect_same_observables(s.observables, c.observables);
  EXPECT_EQ(c.meta.scene_text, s.meta.scene_text);
  EXPECT_EQ(c.meta.scene_path, s.meta.scene_path);
  EXPECT_EQ(c.meta.label, s.meta.label);
  expect_bitwise(c.meta.material.shear_modulus, s.meta.material.shear_modulus, "G");
  expect_bitwise(c.meta.material.poisson, s.meta.material.poisson, "nu");
  expect_bitwise(c.meta.material.density, s.meta.material.density, "rho");
  ASSERT_TRUE(c.meta.star_point.has_value());
  EXPECT_EQ(c.meta.star_point->index, s.meta.star_point->index);
  expect_bitwise(c.meta.star_point->gamma, s.meta.star_point->gamma, "gamma");
  expect_bitwise(c.meta.star_point->gamma_over_phi0, s.meta.star_point->gamma_over_phi0, "g/phi0");
  expect_bitwise(c.meta.star_point->pressure, s.meta.star_point->pressure, "star p");
  expect_bitwise(c.meta.star_point->q, s.meta.star_point->q, "star q");
  EXPECT_EQ(c.schema_version, dem::checkpoint_schema_version);
  EXPECT_EQ(c.creator_version, GRANSTIFF_VERSION_FOR_TESTS);
  EXPECT_FALSE(c.git_hash.empty());
  EXPECT_FALSE(c.build_flags.empty());
}

TEST_F(CheckpointTest, RoundTripTwiceGivesIdenticalRestartState) {
  // Writing what was read must not change a bit: no hidden normalisation on either side.
  const Sample s = make_sample(true);
  dem::write_checkpoint(file("a.h5"), s.state, s.observables, s.meta);
  const dem::Checkpoint a = dem::read_checkpoint(file("a.h5"));
  dem::write_checkpoint(file("b.h5"), a.state, a.observables, a.meta);
  const dem::Checkpoint b = dem::read_checkpoint(file("b.h5"));
  expect_same_state(a.state, b.state);
  expect_same_observables(a.observables, b.observables);
}

TEST_F(CheckpointTest, FrictionlessStateRoundTrips) {
  Sample s = make_sample(false);
  s.meta.scene_path = "";  // empty strings survive too (HDF5 strings cannot have size 0)
  ASSERT_TRUE(s.state.particles.angular_velocity.empty());
  ASSERT_TRUE(s.state.history.empty());
  const std::string path = file("isotropic.h5");
  dem::write_checkpoint(path, s.state, s.observables, s.meta);
  const dem::Checkpoint c = dem::read_checkpoint(path);
  expect_same_state(s.state, c.state);
  EXPECT_FALSE(c.state.particles.rotates());
  EXPECT_TRUE(c.state.history.empty());
  EXPECT_FALSE(c.meta.star_point.has_value());
  EXPECT_EQ(c.meta.scene_path, "");
  EXPECT_EQ(c.meta.scene_text, s.meta.scene_text);
  // The H5MD view has no angular_velocity element without rotations.
  dem::h5::Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  EXPECT_FALSE(dem::h5::exists(f, "/particles/grains/angular_velocity"));
  EXPECT_TRUE(dem::h5::exists(f, "/particles/grains/velocity/value"));
}

TEST_F(CheckpointTest, EmptyPairListRoundTrips) {
  // Before the first neighbour build: no pairs, no adjacency, no forces.
  Sample s = make_sample(false);
  s.state.pairs = dem::PairList{};
  s.state.pair_forces = dem::PairForces{};
  dem::write_checkpoint(file("empty.h5"), s.state, s.observables, s.meta);
  const dem::Checkpoint c = dem::read_checkpoint(file("empty.h5"));
  expect_same_state(s.state, c.state);
}

// ---- atomic writes ----------------------------------------------------------------------------

TEST_F(CheckpointTest, SuccessfulWriteLeavesNoTemporaryFile) {
  const Sample s = make_sample(true);
  dem::write_checkpoint(file("x.h5"), s.state, s.observables, s.meta);
  dem::write_checkpoint(file("x.h5"), s.state, s.observables, s.meta);  // overwrite in place
  EXPECT_TRUE(fs::exists(file("x.h5")));
  EXPECT_TRUE(temp_files().empty());
}

TEST_F(CheckpointTest, WriteIntoMissingFolderThrowsAndLeavesNothing) {
  const Sample s = make_sample(true);
  const std::string path = file("no-such-folder/x.h5");
  try {
    dem::write_checkpoint(path, s.state, s.observables, s.meta);
    ADD_FAILURE() << "write into a missing folder succeeded";
  } catch (const dem::CheckpointError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_FALSE(fs::exists(file("no-such-folder")));
  EXPECT_TRUE(temp_files().empty());
}

TEST_F(CheckpointTest, FailedWriteKeepsTheExistingFile) {
  const Sample good = make_sample(true);
  const std::string path = file("keep.h5");
  dem::write_checkpoint(path, good.state, good.observables, good.meta);
  const std::string before = read_bytes(path);

  Sample bad = make_sample(true);
  bad.state.particles.velocity[4].y() = std::nan("");
  try {
    dem::write_checkpoint(path, bad.state, bad.observables, bad.meta);
    ADD_FAILURE() << "wrote a state with a NaN velocity";
  } catch (const dem::CheckpointError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("/parameters/restart/particles/velocity row 4"));
  }
  EXPECT_EQ(read_bytes(path), before);
  EXPECT_TRUE(temp_files().empty());
  expect_same_state(good.state, dem::read_checkpoint(path).state);
}

TEST_F(CheckpointTest, FailedRenameRemovesTheTemporaryFile) {
  // The target is a non-empty folder: the file is written in full, then the rename fails.
  const Sample s = make_sample(true);
  const std::string path = file("occupied");
  fs::create_directories(fs::path(path) / "inside");
  EXPECT_THROW(dem::write_checkpoint(path, s.state, s.observables, s.meta), dem::CheckpointError);
  EXPECT_TRUE(temp_files().empty());
  EXPECT_TRUE(fs::is_directory(path));
}

TEST_F(CheckpointTest, InconsistentStateIsRefusedBeforeWriting) {
  Sample s = make_sample(true);
  s.state.pairs.shift.pop_back();
  try {
    dem::write_checkpoint(file("x.h5"), s.state, s.observables, s.meta);
    ADD_FAILURE();
  } catch (const dem::CheckpointError& e) {
    EXPECT_THAT(e.what(), HasSubstr("/parameters/restart/pairs/shift has 5 rows, expected 6"));
  }
  EXPECT_FALSE(fs::exists(file("x.h5")));
}

// ---- bad files --------------------------------------------------------------------------------

TEST_F(CheckpointTest, MissingFile) { expect_refused(file("absent.h5"), {"does not exist"}); }

TEST_F(CheckpointTest, RandomBytes) {
  const std::string path = file("random.h5");
  std::mt19937 rng(7);
  std::ofstream out(path, std::ios::binary);
  for (int k = 0; k < 100000; ++k) out.put(static_cast<char>(rng()));
  out.close();
  expect_refused(path, {"not an HDF5 file"});
}

TEST_F(CheckpointTest, TruncatedFile) {
  const Sample s = make_sample(true);
  const std::string path = file("truncated.h5");
  dem::write_checkpoint(path, s.state, s.observables, s.meta);
  fs::resize_file(path, fs::file_size(path) / 2);
  expect_refused(path, {});
}

TEST_F(CheckpointTest, NewerSchemaVersion) {
  const auto path = edited([](hid_t f) { set_schema_version(f, dem::checkpoint_schema_version + 1); });
  expect_refused(path, {"granstiff_schema_version", "newer"});
}

TEST_F(CheckpointTest, OlderSchemaVersion) {
  const auto path = edited([](hid_t f) { set_schema_version(f, dem::checkpoint_schema_version - 1); });
  expect_refused(path, {"granstiff_schema_version", "older"});
}

TEST_F(CheckpointTest, MissingSchemaVersion) {
  const auto path = edited([](hid_t f) { H5Adelete(f, "granstiff_schema_version"); });
  expect_refused(path, {"granstiff_schema_version", "missing"});
}

TEST_F(CheckpointTest, MissingDataset) {
  const auto path =
      edited([](hid_t f) { H5Ldelete(f, "/parameters/restart/particles/mass", H5P_DEFAULT); });
  expect_refused(path, {"/parameters/restart/particles/mass is missing"});
}

TEST_F(CheckpointTest, PairListWithRowsMissing) {
  const auto path = edited([](hid_t f) {
    const std::vector<std::int32_t> first = {0, 2, 2, 4, 4};  // 5 rows for 6 pairs
    replace(f, "/parameters/restart/pairs/first", H5T_NATIVE_INT32, first.data(), {5});
  });
  expect_refused(path, {"/parameters/restart/pairs/second has 6 rows, expected 5 (pairs/first)"});
}

TEST_F(CheckpointTest, WrongShape) {
  const auto path = edited([](hid_t f) {
    const std::vector<double> v(14, 0.5);
    replace(f, "/parameters/restart/particles/velocity", H5T_NATIVE_DOUBLE, v.data(), {7, 2});
  });
  expect_refused(path, {"/parameters/restart/particles/velocity has shape [7,2], expected [rows,3]"});
}

TEST_F(CheckpointTest, WrongCellShape) {
  const auto path = edited([](hid_t f) {
    const std::vector<double> v(6, 1.0);
    replace(f, "/parameters/restart/cell", H5T_NATIVE_DOUBLE, v.data(), {2, 3});
  });
  expect_refused(path, {"/parameters/restart/cell has shape [2,3], expected [3,3]"});
}

TEST_F(CheckpointTest, WrongDtype) {
  const auto path = edited([](hid_t f) {
    const std::vector<float> v(7, 1e-4f);
    replace(f, "/parameters/restart/particles/radius", H5T_NATIVE_FLOAT, v.data(), {7});
  });
  expect_refused(path, {"/parameters/restart/particles/radius has dtype float32, expected float64"});
}

TEST_F(CheckpointTest, NaNInPositions) {
  const auto path = edited([](hid_t f) {
    std::vector<dem::Vec3> s = make_sample(true).state.particles.position;
    s[2].z() = std::nan("");
    overwrite(f, "/parameters/restart/particles/position", H5T_NATIVE_DOUBLE, s);
  });
  expect_refused(path, {"/parameters/restart/particles/position row 2 is not finite"});
}

TEST_F(CheckpointTest, InfiniteTimeStep) {
  const auto path = edited([](hid_t f) {
    overwrite(f, "/parameters/restart/time_step", H5T_NATIVE_DOUBLE,
              std::vector<double>{INFINITY});
  });
  expect_refused(path, {"/parameters/restart/time_step is inf"});
}

TEST_F(CheckpointTest, NegativeRadius) {
  const auto path = edited([](hid_t f) {
    std::vector<double> r = make_sample(true).state.particles.radius;
    r[1] = -1e-4;
    overwrite(f, "/parameters/restart/particles/radius", H5T_NATIVE_DOUBLE, r);
  });
  expect_refused(path, {"/parameters/restart/particles/radius row 1 is -1e-04, expected a finite value > 0"});
}

TEST_F(CheckpointTest, NegativeMass) {
  const auto path = edited([](hid_t f) {
    std::vector<double> m = make_sample(true).state.particles.mass;
    m[6] = -2.0;
    overwrite(f, "/parameters/restart/particles/mass", H5T_NATIVE_DOUBLE, m);
  });
  expect_refused(path, {"/parameters/restart/particles/mass row 6 is -2"});
}

TEST_F(CheckpointTest, PairIndexOutOfRange) {
  const auto path = edited([](hid_t f) {
    std::vector<std::int32_t> second = make_sample(true).state.pairs.second;
    second[3] = 12;
    overwrite(f, "/parameters/restart/pairs/second", H5T_NATIVE_INT32, second);
  });
  expect_refused(path, {"/parameters/restart/pairs/second row 3 is 12, out of range [0, 7)"});
}

TEST_F(CheckpointTest, AdjacencyOutOfRange) {
  const auto path = edited([](hid_t f) {
    std::vector<std::int32_t> adj = make_sample(true).state.pairs.adjacency;
    adj[0] = -1;
    overwrite(f, "/parameters/restart/pairs/adjacency", H5T_NATIVE_INT32, adj);
  });
  expect_refused(path, {"/parameters/restart/pairs/adjacency row 0 is -1"});
}

TEST_F(CheckpointTest, AdjacencyInAnotherOrderIsRefused) {
  // In range but not the adjacency of the pair list: the gather would sum in another order.
  const auto path = edited([](hid_t f) {
    std::vector<std::int32_t> adj = make_sample(true).state.pairs.adjacency;
    std::swap(adj[0], adj[1]);
    overwrite(f, "/parameters/restart/pairs/adjacency", H5T_NATIVE_INT32, adj);
  });
  expect_refused(path, {"/parameters/restart/pairs/adjacency row 0 is", "derived from pairs/first"});
}

TEST_F(CheckpointTest, EmptyAdjacencyIsDerived) {
  const auto path = edited([](hid_t f) {
    const std::vector<std::int32_t> none;
    replace(f, "/parameters/restart/pairs/adjacency_offset", H5T_NATIVE_INT32, none.data(), {0});
    replace(f, "/parameters/restart/pairs/adjacency", H5T_NATIVE_INT32, none.data(), {0});
  });
  const Sample s = make_sample(true);
  expect_same_state(s.state, dem::read_checkpoint(path).state);
}

TEST_F(CheckpointTest, SlidingFlagOnAPairOutOfContact) {
  // Pair 1 of the sample is out of contact (zero stored normal): a sliding flag there is refused,
  // since the force routine relies on such pairs carrying no history.
  const auto path = edited([](hid_t f) {
    std::vector<std::uint8_t> sliding = make_sample(true).state.history.sliding;
    sliding[1] = 1;
    overwrite(f, "/parameters/restart/history/sliding", H5T_NATIVE_UINT8, sliding);
  });
  expect_refused(path, {"/parameters/restart/history/tangential_force row 1",
                        "while history/normal is zero"});
}

TEST_F(CheckpointTest, HistoryOfAnotherLength) {
  const auto path = edited([](hid_t f) {
    const std::vector<std::uint8_t> sliding = {0, 1, 0};
    replace(f, "/parameters/restart/history/sliding", H5T_NATIVE_UINT8, sliding.data(), {3});
  });
  expect_refused(path, {"/parameters/restart/history/sliding has 3 rows, expected 6"});
}

TEST_F(CheckpointTest, RngStateNotAString) {
  const auto path = edited([](hid_t f) {
    const double v = 1.0;
    replace(f, "/parameters/restart/rng_state", H5T_NATIVE_DOUBLE, &v, {});
  });
  expect_refused(path, {"/parameters/restart/rng_state has dtype float64, expected string"});
}

TEST_F(CheckpointTest, MissingObservable) {
  const auto path = edited([](hid_t f) { H5Ldelete(f, "/observables/q_normal", H5P_DEFAULT); });
  expect_refused(path, {"/observables/q_normal/value is missing"});
}

// ---- integrity of the restart layer --------------------------------------------------------------

// Flips one bit of a dataset's stored bytes in the file itself (not through HDF5's writer, which
// would be a legitimate edit): what a bad disk or a bad copy does.
void flip_stored_byte(const std::string& path, const std::string& dataset, hsize_t byte) {
  haddr_t offset = HADDR_UNDEF;
  {
    dem::h5::Id f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
    dem::h5::Id ds(H5Dopen2(f, dataset.c_str(), H5P_DEFAULT), H5Dclose);
    ASSERT_GE(ds.get(), 0);
    offset = H5Dget_offset(ds);  // contiguous storage: the data's place in the file
  }
  ASSERT_NE(offset, HADDR_UNDEF);
  std::fstream io(path, std::ios::in | std::ios::out | std::ios::binary);
  io.seekg(static_cast<std::streamoff>(offset + byte));
  char c = 0;
  io.read(&c, 1);
  c = static_cast<char>(c ^ 0x10);
  io.seekp(static_cast<std::streamoff>(offset + byte));
  io.write(&c, 1);
  ASSERT_TRUE(io.good());
}

TEST_F(CheckpointTest, FlippedByteInTheRestartLayerIsRefused) {
  const Sample s = make_sample(true);
  for (const std::string field : {"particles/mass", "pairs/first", "history/tangential_force", "cell", "time_step"}) {
    SCOPED_TRACE(field);
    const std::string path = file("flipped.h5");
    dem::write_checkpoint(path, s.state, s.observables, s.meta);
    ASSERT_NO_THROW(dem::read_checkpoint(path));
    flip_stored_byte(path, "/parameters/restart/" + field, 1);
    expect_refused(path, {"/parameters/restart/" + field + " fails its checksum", "damaged"});
  }
}

TEST_F(CheckpointTest, FileWithoutChecksumsStillReads) {
  // As written before the restart layer was sealed: no crc32 attributes anywhere.
  const Sample s = make_sample(true);
  const std::string path = file("unsealed.h5");
  dem::write_checkpoint(path, s.state, s.observables, s.meta);
  {
    dem::h5::Id f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    dem::h5::Id g = dem::h5::open_group(f, "/parameters/restart");
    ASSERT_TRUE(dem::h5::has_attr(g, "checksums"));
    ASSERT_GE(H5Adelete(g, "checksums"), 0);
    dem::h5::Id mass(H5Dopen2(g, "particles/mass", H5P_DEFAULT), H5Dclose);
    ASSERT_GE(H5Adelete(mass, "crc32"), 0);
  }
  expect_same_state(s.state, dem::read_checkpoint(path).state);
}

}  // namespace
