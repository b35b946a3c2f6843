// History files: round trip of every observable over many rows, atomic rewrite, bad files.
#include "libdem/io/history.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>

#include "tests/checkpoint/sample_state.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

class HistoryTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("granstiff-history-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  fs::path dir_;
};

dem::History sample_history(int rows) {
  dem::History h;
  for (int k = 0; k < rows; ++k) {
    dem::Observables o = granstiff_test::make_sample(true).observables;
    o.step = 1000 * k + 7;
    o.time = 1e-6 * k + 1.0 / 3.0;
    o.stress *= 1.0 + 0.1 * k;
    o.fabric(0, 1) += 1e-3 * k;
    o.pressure += k / 7.0;
    o.q -= k / 11.0;
    o.n_contacts = 4 + k;
    o.n_rattlers = k % 3;
    o.kinetic_energy *= k + 1;
    h.append(o);
  }
  return h;
}

// Every member is an int64, a double or a Mat3 (nine doubles), so there is no padding and the
// object's bytes are its values (ObservablesHaveNoNewField guards that assumption).
bool same_bits(const dem::Observables& a, const dem::Observables& b) {
  return std::memcmp(&a, &b, sizeof a) == 0;
}

TEST(HistoryLayout, ObservablesHaveNoNewField) {
  // 63 eight-byte values: step, time, 5 tensors, 16 other scalars. A new field of
  // dem::Observables must be added to the field tables in libdem/io/h5_util.cpp (which checkpoints
  // and histories share) and to docs/checkpoint.md, then this count updated.
  EXPECT_EQ(sizeof(dem::Observables), 63 * sizeof(double));
}

TEST_F(HistoryTest, RoundTripIsBitwise) {
  const dem::History h = sample_history(25);
  dem::write_history(file("history.h5"), h);
  const dem::History back = dem::read_history(file("history.h5"));
  ASSERT_EQ(back.rows.size(), h.rows.size());
  for (std::size_t k = 0; k < h.rows.size(); ++k) EXPECT_TRUE(same_bits(h.rows[k], back.rows[k])) << k;
}

TEST_F(HistoryTest, EmptyHistoryRoundTrips) {
  dem::write_history(file("empty.h5"), dem::History{});
  EXPECT_TRUE(dem::read_history(file("empty.h5")).rows.empty());
}

TEST_F(HistoryTest, RewriteReplacesAtomically) {
  dem::write_history(file("h.h5"), sample_history(3));
  dem::write_history(file("h.h5"), sample_history(5));
  EXPECT_EQ(dem::read_history(file("h.h5")).rows.size(), 5u);
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_TRUE(e.path().filename().string().find(".tmp") == std::string::npos &&
                e.path().filename().string().find("granstiff-tmp") == std::string::npos)
        << e.path();
}

TEST_F(HistoryTest, WriteIntoMissingFolderThrows) {
  const std::string path = file("missing/h.h5");
  try {
    dem::write_history(path, sample_history(2));
    ADD_FAILURE();
  } catch (const dem::CheckpointError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
}

TEST_F(HistoryTest, ACheckpointIsNotAHistory) {
  const auto s = granstiff_test::make_sample(false);
  dem::write_checkpoint(file("c.h5"), s.state, s.observables, s.meta);
  try {
    dem::read_history(file("c.h5"));
    ADD_FAILURE();
  } catch (const dem::CheckpointError& e) {
    EXPECT_THAT(e.what(), HasSubstr("granstiff_history_schema_version"));
  }
}

TEST_F(HistoryTest, MissingFile) {
  EXPECT_THROW(dem::read_history(file("none.h5")), dem::CheckpointError);
}

}  // namespace
