#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "formats/trajectory/euroc.h"
#include "formats/trajectory/kitti.h"
#include "formats/trajectory/pose_trajectory.h"
#include "formats/trajectory/tum.h"
#include "stagekit/errors.h"

namespace fs = std::filesystem;

namespace metroloc {
namespace {

class TrajectoryFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("metroloc-trajectory-formats-" + std::to_string(::getpid()) + "-" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p;
  }

  // The InputError message of reading `text` as `format`, or "" if it reads.
  std::string errorOf(const std::string& name, const std::string& text, TrajectoryFormat format) {
    const fs::path p = write(name, text);
    try {
      readTrajectory(p, format);
    } catch (const InputError& e) {
      return e.what();
    }
    return "";
  }

  fs::path dir_;
};

TEST_F(TrajectoryFiles, TumRowsBecomePoses) {
  const fs::path f = write("a.txt",
                           "# timestamp tx ty tz qx qy qz qw\n"
                           "\n"
                           "1311868164.363181 1 2 3 0 0 0 1\n"
                           "  1311868164.4\t-1.5e-1 0 +2 0 0 0.7071067811865476 0.7071067811865476  \n");
  const PoseTrajectory t = readTumTrajectory(f);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamps_s[0], 1311868164.363181);
  EXPECT_EQ(t.T_world_body[0].translation(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(t.T_world_body[1].translation(), Eigen::Vector3d(-0.15, 0, 2));
  // qz = qw = 1/sqrt(2): a quarter turn about z, x to y.
  EXPECT_LT((t.T_world_body[1].linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
}

TEST_F(TrajectoryFiles, TumWriterRoundTripsExactly) {
  PoseTrajectory t;
  for (int i = 0; i < 20; ++i) {
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = Eigen::AngleAxisd(0.3 * i - 2.0, Eigen::Vector3d(1, -2, 3).normalized()).toRotationMatrix();
    T.translation() << 1.0 / 3.0 * i, -1e-7 * i, 12345.678901234567;
    t.stamps_s.push_back(1403715524.907143168 + 0.1 / 3.0 * i);
    t.T_world_body.push_back(T);
  }
  const fs::path f = dir_ / "out.tum";
  writeTumTrajectoryFile(f, t);
  EXPECT_FALSE(fs::exists(dir_ / "out.tum.tmp"));
  const PoseTrajectory back = readTumTrajectory(f);
  ASSERT_EQ(back.size(), t.size());
  for (std::size_t i = 0; i < t.size(); ++i) {
    EXPECT_EQ(back.stamps_s[i], t.stamps_s[i]);
    EXPECT_EQ(back.T_world_body[i].translation(), t.T_world_body[i].translation());
    EXPECT_LT((back.T_world_body[i].linear() - t.T_world_body[i].linear()).norm(), 1e-15);
  }
  PoseTrajectory no_time;
  no_time.T_world_body.push_back(Eigen::Isometry3d::Identity());
  std::ostringstream out;
  EXPECT_THROW(writeTumTrajectory(out, no_time), std::invalid_argument);
}

TEST_F(TrajectoryFiles, KittiRowsAreTheMatrixAsPrinted) {
  const fs::path f = write("k.txt",
                           "1 0 0 0.5 0 1 0 -0.25 0 0 1 2\n"
                           "0.999999940 0 0 1 0 0.999999940 0 0 0 0 1 3\n");
  const PoseTrajectory t = readKittiTrajectory(f);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_FALSE(t.hasStamps());
  EXPECT_EQ(t.T_world_body[0].translation(), Eigen::Vector3d(0.5, -0.25, 2));
  EXPECT_EQ(t.T_world_body[1].linear()(0, 0), 0.999999940);  // not re-orthonormalised
}

TEST_F(TrajectoryFiles, EurocTimeIsNanosecondsAndQuaternionsAreWFirst) {
  const fs::path f = write("gt.csv",
                           "#timestamp, p_RS_R_x [m], p_RS_R_y [m], p_RS_R_z [m], q_RS_w [], q_RS_x [], q_RS_y [], q_RS_z []\n"
                           "1403715524907143168,0.5, 2.0,0.97,0.7071067811865476,0,0,0.7071067811865476\n"
                           "1403715524912143104,0.6,2.0,0.97,1,0,0,0\n");
  const PoseTrajectory t = readEurocTrajectory(f);
  ASSERT_EQ(t.size(), 2u);
  EXPECT_EQ(t.stamps_s[0], static_cast<double>(1403715524907143168LL) / 1e9);
  EXPECT_NEAR(t.stamps_s[1] - t.stamps_s[0], 0.005, 1e-6);
  EXPECT_LT((t.T_world_body[0].linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-15);
  EXPECT_EQ(t.T_world_body[1].translation(), Eigen::Vector3d(0.6, 2.0, 0.97));
}

TEST_F(TrajectoryFiles, MalformedRowsNameFileLineAndField) {
  using F = TrajectoryFormat;
  const std::string ok = "1.0 0 0 0 0 0 0 1\n";
  struct Case {
    std::string text;
    F format;
    std::string needle;
  } cases[] = {
      {ok + "2.0 0 0 0 0 0 1\n", F::kTum, ":2: expected 8 columns"},
      {ok + "2.0 0 0 0 0 0 0 1 9\n", F::kTum, "found 9"},
      {ok + "2.0 0 0 nan 0 0 0 1\n", F::kTum, ":2: tz: nan"},
      {ok + "2.0 0 inf 0 0 0 0 1\n", F::kTum, ":2: ty: inf"},
      {ok + "2.0 0 0 0 0 0 0 1x\n", F::kTum, ":2: qw: not a number: '1x'"},
      {ok + "0.5 0 0 0 0 0 0 1\n", F::kTum, ":2: timestamp: 0.5 is before 1 on line 1"},
      {ok + "2.0 0 0 0 0 0 0 0\n", F::kTum, ":2: quaternion: norm 0"},
      {"# only a comment\n", F::kTum, "no poses"},
      {"", F::kKitti, "no poses"},
      {"1 0 0 0 0 1 0 0 0 0 1\n", F::kKitti, ":1: expected 12 columns"},
      {"1 0 0 0 0 1 0 0 0 0 -1 0\n", F::kKitti, ":1: rotation"},
      {"1 0 0 0 0 1 0 0 0 0 1 nan\n", F::kKitti, ":1: tz: nan"},
      {"1,0,0,0,1,0,0\n", F::kEuroc, ":1: expected at least 8 columns"},
      {"1.5,0,0,0,1,0,0,0\n", F::kEuroc, ":1: timestamp: not an integer"},
      {"2,0,0,0,1,0,0,0\n1,0,0,0,1,0,0,0\n", F::kEuroc, ":2: timestamp"},
      {"1,0,0,0,1,0,0,0\n2,0,0,0,1,0,0,0,5\n", F::kEuroc, ":2: 9 columns, but 8 on line 1"},
      {"1,0,0,0,1,0,0,\n", F::kEuroc, ":1: q_z: not a number"},
  };
  int k = 0;
  for (const auto& c : cases) {
    const std::string name = "bad" + std::to_string(k++) + ".txt";
    const std::string message = errorOf(name, c.text, c.format);
    EXPECT_NE(message.find((dir_ / name).string()), std::string::npos) << message;
    EXPECT_NE(message.find(c.needle), std::string::npos) << "want '" << c.needle << "' in: " << message;
  }
}

TEST_F(TrajectoryFiles, EqualTimestampsAreAllowed) {
  const PoseTrajectory t = readTumTrajectory(write("dup.txt", "1 0 0 0 0 0 0 1\n1 1 0 0 0 0 0 1\n"));
  EXPECT_EQ(t.size(), 2u);
}

TEST_F(TrajectoryFiles, FormatsByNameAndByContent) {
  EXPECT_EQ(trajectoryFormatFromName("kitti"), TrajectoryFormat::kKitti);
  EXPECT_FALSE(trajectoryFormatFromName("KITTI").has_value());
  EXPECT_STREQ(trajectoryFormatName(TrajectoryFormat::kEuroc), "euroc");
  EXPECT_EQ(detectTrajectoryFormat(write("x.csv", "")), TrajectoryFormat::kEuroc);
  EXPECT_EQ(detectTrajectoryFormat(write("t.txt", "# c\n1 0 0 0 0 0 0 1\n")), TrajectoryFormat::kTum);
  EXPECT_EQ(detectTrajectoryFormat(write("k.txt", "1 0 0 0 0 1 0 0 0 0 1 0\n")), TrajectoryFormat::kKitti);
  EXPECT_THROW(detectTrajectoryFormat(write("s.txt", "1 2 3\n")), InputError);
  EXPECT_THROW(readTrajectory(dir_ / "missing.txt", TrajectoryFormat::kTum), InputError);
}

}  // namespace
}  // namespace metroloc
