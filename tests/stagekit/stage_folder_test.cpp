#include "stagekit/stage_folder.h"

#include <fstream>

#include <gtest/gtest.h>

namespace fs = std::filesystem;
using metroloc::StageFolder;

namespace {

class StageFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    run = fs::temp_directory_path() / ("metroloc-stagefolder-" + std::to_string(::getpid()) + "-" +
                                      ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(run);
    fs::create_directories(run);
  }
  void TearDown() override { fs::remove_all(run); }
  static std::string read(const fs::path& p) {
    std::ifstream in(p);
    return std::string(std::istreambuf_iterator<char>(in), {});
  }
  fs::path run;
};

TEST_F(StageFolderTest, NothingIsVisibleUntilCommit) {
  {
    StageFolder f(run, "export");
    std::ofstream(f.tmpDir() / "a.txt") << "new";
    EXPECT_TRUE(fs::exists(run / "export.tmp" / "a.txt"));
    EXPECT_FALSE(fs::exists(run / "export"));
    f.commit();
  }
  EXPECT_EQ(read(run / "export" / "a.txt"), "new");
  EXPECT_FALSE(fs::exists(run / "export.tmp"));
}

TEST_F(StageFolderTest, CommitReplacesThePreviousOutputWhole) {
  fs::create_directories(run / "export");
  std::ofstream(run / "export" / "old_only.txt") << "old";
  {
    StageFolder f(run, "export");
    std::ofstream(f.tmpDir() / "a.txt") << "new";
    f.commit();
  }
  EXPECT_EQ(read(run / "export" / "a.txt"), "new");
  EXPECT_FALSE(fs::exists(run / "export" / "old_only.txt"));
  EXPECT_FALSE(fs::exists(run / "export.tmp"));
}

TEST_F(StageFolderTest, AFailureLeavesThePreviousOutputAndNoTemporary) {
  fs::create_directories(run / "export");
  std::ofstream(run / "export" / "a.txt") << "old";
  try {
    StageFolder f(run, "export");
    std::ofstream(f.tmpDir() / "a.txt") << "half";
    throw std::runtime_error("stage failed");
  } catch (const std::runtime_error&) {
  }
  EXPECT_EQ(read(run / "export" / "a.txt"), "old");
  EXPECT_FALSE(fs::exists(run / "export.tmp"));
}

TEST_F(StageFolderTest, AStaleTemporaryFromAKilledRunIsRemoved) {
  fs::create_directories(run / "export.tmp");
  std::ofstream(run / "export.tmp" / "half.bin") << "half";
  StageFolder f(run, "export");
  EXPECT_FALSE(fs::exists(f.tmpDir() / "half.bin"));
}

TEST_F(StageFolderTest, TwoRunsOfOneStageCannotOverlap) {
  StageFolder first(run, "export");
  EXPECT_THROW(StageFolder second(run, "export"), std::runtime_error);
  StageFolder other(run, "refine");  // another stage is fine
  SUCCEED();
}

TEST_F(StageFolderTest, AMissingRunFolderIsAnInputError) {
  EXPECT_ANY_THROW(StageFolder f(run / "nope", "export"));
}

}  // namespace
