// write_file_atomically / write_text_atomically: the target appears whole or not at all, no
// temporary outlives a write, errors name the file and its folder; the sweep of stale temporaries
// removes only granstiff's own.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "libdem/io/atomic_file.hpp"
#include "libdem/io/text_file.hpp"

namespace {

namespace fs = std::filesystem;
using testing::HasSubstr;

class AtomicFileTest : public testing::Test {
 protected:
  void SetUp() override {
    const auto* info = testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() / ("granstiff-atomic-" + std::to_string(::getpid()) + "-" + info->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    fs::permissions(dir_, fs::perms::owner_all, fs::perm_options::add);
    fs::remove_all(dir_);
  }
  std::string file(const std::string& name) const { return (dir_ / name).string(); }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir_;
};

TEST_F(AtomicFileTest, TextTargetAppearsWhole) {
  const std::string path = file("table.csv");
  std::string big(1 << 20, 'x');
  dem::write_text_atomically(path, big);
  EXPECT_EQ(dem::read_text(path), big);
  dem::write_text_atomically(path, [](std::ostream& out) { out << "a,b\n1,2\n"; });
  EXPECT_EQ(dem::read_text(path), "a,b\n1,2\n");
  EXPECT_EQ(names(), std::vector<std::string>{"table.csv"});
}

TEST_F(AtomicFileTest, PathWriterGetsATemporaryBesideTheTarget) {
  const std::string path = file("data.bin");
  std::string seen;
  dem::write_file_atomically(path, [&](const std::string& tmp) {
    seen = tmp;
    EXPECT_FALSE(fs::exists(path));  // the target is not touched while the writer runs
    std::ofstream(tmp) << "payload";
  });
  EXPECT_EQ(fs::path(seen).parent_path(), dir_);
  EXPECT_TRUE(dem::is_atomic_temporary(fs::path(seen).filename().string())) << seen;
  EXPECT_EQ(dem::read_text(path), "payload");
  EXPECT_FALSE(fs::exists(seen));
}

TEST_F(AtomicFileTest, ThrowingWriterLeavesTheTargetAndNoTemporary) {
  const std::string path = file("results.csv");
  dem::write_text_atomically(path, "old\n");
  try {
    dem::write_text_atomically(path, [](std::ostream& out) {
      out << "half a table";
      throw std::runtime_error("the writer failed");
    });
    ADD_FAILURE() << "no exception";
  } catch (const dem::AtomicWriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr(path));
    EXPECT_THAT(e.what(), HasSubstr("the writer failed"));
  }
  EXPECT_EQ(dem::read_text(path), "old\n");
  EXPECT_EQ(names(), std::vector<std::string>{"results.csv"});
  // The same for a path writer that created its file before failing.
  EXPECT_THROW(dem::write_file_atomically(path,
                                          [](const std::string& tmp) {
                                            std::ofstream(tmp) << "partial";
                                            throw std::runtime_error("disk full");
                                          }),
               dem::AtomicWriteError);
  EXPECT_EQ(dem::read_text(path), "old\n");
  EXPECT_EQ(names(), std::vector<std::string>{"results.csv"});
}

TEST_F(AtomicFileTest, ReadOnlyFolderIsAnErrorNamingIt) {
  // Permissions do not stop root; /sys is read-only for everyone.
  fs::permissions(dir_, fs::perms::owner_read | fs::perms::owner_exec, fs::perm_options::replace);
  const bool enforced = !std::ofstream(file("probe"));
  const fs::path folder = enforced ? dir_ : fs::path("/sys");
  const std::string path = (folder / "out.json").string();
  try {
    dem::write_text_atomically(path, "{}\n");
    ADD_FAILURE() << "wrote into read-only " << folder;
  } catch (const dem::AtomicWriteError& e) {
    EXPECT_THAT(e.what(), HasSubstr("folder " + folder.string()));
    EXPECT_THAT(e.what(), HasSubstr(path));
  }
  EXPECT_FALSE(fs::exists(path));
}

TEST_F(AtomicFileTest, TargetThatIsAFolderIsRefusedAndLeftAlone) {
  const std::string path = file("occupied");
  fs::create_directories(fs::path(path) / "inside");
  EXPECT_THROW(dem::write_text_atomically(path, "x"), dem::AtomicWriteError);
  EXPECT_TRUE(fs::is_directory(fs::path(path) / "inside"));
  EXPECT_EQ(names(), std::vector<std::string>{"occupied"});
}

TEST_F(AtomicFileTest, SweepRemovesOnlyGranstiffTemporaries) {
  const std::string ours = fs::path(dem::atomic_temporary_for(file("restart.h5"))).filename().string();
  for (const std::string& n : {ours, std::string(".history.h5.granstiff-tmp-123-4"), std::string("notes.tmp.txt"),
                               std::string("restart.h5.tmp"), std::string("x.granstiff-tmp-1-2"),
                               std::string(".a.granstiff-tmp-1-2.bak"), std::string("scene.toml")})
    std::ofstream(file(n)) << "user data";
  EXPECT_EQ(dem::remove_stale_temporaries(dir_.string()), 2);
  EXPECT_EQ(names(), (std::vector<std::string>{".a.granstiff-tmp-1-2.bak", "notes.tmp.txt", "restart.h5.tmp",
                                               "scene.toml", "x.granstiff-tmp-1-2"}));
}

TEST(ReadText, MissingFileIsAnErrorNamingIt) {
  try {
    dem::read_text("/nonexistent/scene.toml");
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_THAT(e.what(), HasSubstr("/nonexistent/scene.toml"));
  }
}

}  // namespace
