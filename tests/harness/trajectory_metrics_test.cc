// The trajectory scores against hand-computed cases: an alignment removes
// exactly what it may, RPE of a constant-velocity drift, evo's association
// and statistics, and the two file formats.
#include "harness/trajectory_metrics.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "models/params.h"
#include "harness/trajectory_file.h"

namespace murk {
namespace {

// A helix with a turning attitude: positions span three dimensions.
Trajectory Helix(int n = 200) {
  Trajectory t;
  for (int k = 0; k < n; ++k) {
    const double s = 0.05 * k;
    StampedPose p;
    p.t_s = 0.1 * k;
    p.p = Eigen::Vector3d(3.0 * std::cos(s), 2.0 * std::sin(s), 0.2 * s);
    p.q = Eigen::Quaterniond(Eigen::AngleAxisd(s, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(0.1 * std::sin(3 * s), Eigen::Vector3d::UnitX()));
    t.push_back(p);
  }
  return t;
}

Trajectory Transformed(const Trajectory& t, const Similarity& S) {
  Trajectory out;
  for (const StampedPose& p : t) out.push_back(S.Apply(p));
  return out;
}

double Ate(const Trajectory& gt, const Trajectory& est, Alignment a) {
  const PosePairs pairs = Associate(gt, est, 0.01);
  return Statistics(AbsolutePositionErrors(pairs, Align(pairs, a))).rmse;
}

Similarity Offset(double s = 1.0) {
  Similarity S;
  S.s = s;
  S.R = (Eigen::AngleAxisd(0.6, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(0.2, Eigen::Vector3d::UnitX()))
            .toRotationMatrix();
  S.t = Eigen::Vector3d(1.5, -2.0, 0.7);
  return S;
}

TEST(TrajectoryMetrics, Se3RemovesAKnownRigidOffsetExactly) {
  const Trajectory gt = Helix();
  const Similarity S = Offset();
  const Trajectory est = Transformed(gt, S);
  EXPECT_GT(Ate(gt, est, Alignment::kNone), 1.0);
  EXPECT_LT(Ate(gt, est, Alignment::kSe3), 1e-9);
  const PosePairs pairs = Associate(gt, est, 0.01);
  const Similarity A = Align(pairs, Alignment::kSe3);
  EXPECT_NEAR(A.s, 1.0, 1e-12);
  EXPECT_LT((A.R - S.R.transpose()).norm(), 1e-9);  // the inverse of the offset
  EXPECT_LT((A.t + S.R.transpose() * S.t).norm(), 1e-9);
  // The roll is not a yaw: posyaw cannot remove it.
  EXPECT_GT(Ate(gt, est, Alignment::kPosYaw), 0.05);
}

TEST(TrajectoryMetrics, PosYawRemovesAYawAndATranslation) {
  const Trajectory gt = Helix();
  Similarity S;
  S.R = Eigen::AngleAxisd(-1.1, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  S.t = Eigen::Vector3d(-4.0, 2.0, 1.0);
  EXPECT_LT(Ate(gt, Transformed(gt, S), Alignment::kPosYaw), 1e-9);
}

TEST(TrajectoryMetrics, Sim3RecoversTheScale) {
  const Trajectory gt = Helix();
  const Trajectory est = Transformed(gt, Offset(0.5));
  const PosePairs pairs = Associate(gt, est, 0.01);
  EXPECT_NEAR(Align(pairs, Alignment::kSim3).s, 2.0, 1e-9);
  EXPECT_LT(Ate(gt, est, Alignment::kSim3), 1e-9);
  EXPECT_GT(Ate(gt, est, Alignment::kSe3), 0.3);  // without scale the shape does not fit
}

// Truth along x at 1 m/s, the estimate drifting 0.1 m/s along y, 10 Hz:
// per frame the relative translations differ by 0.01 m along y.
TEST(TrajectoryMetrics, RpeOfAConstantVelocityDrift) {
  PosePairs pairs;
  for (int k = 0; k < 101; ++k) {
    StampedPose g;
    g.t_s = 0.1 * k;
    g.p = Eigen::Vector3d(g.t_s, 0.0, 1.0);
    StampedPose e = g;
    e.p.y() = 0.1 * g.t_s;
    pairs.gt.push_back(g);
    pairs.est.push_back(e);
  }
  const RelativeErrors per_frame = RelativePoseErrors(pairs, 1, DeltaUnit::kFrames);
  ASSERT_EQ(per_frame.pairs.size(), 100u);
  EXPECT_NEAR(Statistics(per_frame.translation_m).rmse, 0.01, 1e-12);
  EXPECT_NEAR(Statistics(per_frame.translation_m).std, 0.0, 1e-12);
  EXPECT_NEAR(Statistics(per_frame.rotation_deg).max, 0.0, 1e-9);
  const RelativeErrors every5 = RelativePoseErrors(pairs, 5, DeltaUnit::kFrames);
  ASSERT_EQ(every5.pairs.size(), 20u);
  EXPECT_EQ(every5.pairs[1].first, 5u);
  EXPECT_EQ(every5.pairs[1].second, 10u);
  EXPECT_NEAR(every5.translation_m[0], 0.05, 1e-12);
  // By path: the estimate moves √(0.1² + 0.01²) = 0.1005 m per frame, so its
  // path first reaches 2 m at frame 20; pairs (20, 40), (40, 60), (60, 80),
  // (80, 100), each 2 s apart: 0.2 m.
  const RelativeErrors by_path = RelativePoseErrors(pairs, 2.0, DeltaUnit::kMeters);
  ASSERT_EQ(by_path.pairs.size(), 4u);
  EXPECT_EQ(by_path.pairs[0].first, 20u);
  EXPECT_EQ(by_path.pairs[0].second, 40u);
  EXPECT_NEAR(Statistics(by_path.translation_m).rmse, 0.2, 1e-12);
}

TEST(TrajectoryMetrics, RpeSeesARotationDrift) {
  PosePairs pairs;
  for (int k = 0; k < 11; ++k) {
    StampedPose g;
    g.t_s = k;
    StampedPose e = g;
    e.q = Eigen::Quaterniond(Eigen::AngleAxisd(k * M_PI / 180.0, Eigen::Vector3d::UnitY()));
    pairs.gt.push_back(g);
    pairs.est.push_back(e);
  }
  const RelativeErrors r = RelativePoseErrors(pairs, 1, DeltaUnit::kFrames);
  EXPECT_NEAR(Statistics(r.rotation_deg).rmse, 1.0, 1e-9);
  EXPECT_NEAR(Statistics(r.translation_m).max, 0.0, 1e-12);
}

// evo: the shorter trajectory's stamps each find the nearest of the
// longer's; pairs farther apart than max_diff are dropped.
TEST(TrajectoryMetrics, AssociationPairsNearestStampsWithinMaxDiff) {
  Trajectory gt, est;
  for (int k = 0; k < 100; ++k) gt.push_back({0.005 * k, Eigen::Vector3d(k, 0, 0), Eigen::Quaterniond::Identity()});
  for (double t : {0.0104, 0.1, 0.2008, 0.6, 0.9}) est.push_back({t, Eigen::Vector3d(t, 0, 0), Eigen::Quaterniond::Identity()});
  const PosePairs pairs = Associate(gt, est, 0.001);
  ASSERT_EQ(pairs.est.size(), 3u);  // 0.6 and 0.9 lie past the truth's end (0.495 s)
  EXPECT_DOUBLE_EQ(pairs.gt[0].t_s, 0.01);
  EXPECT_DOUBLE_EQ(pairs.gt[1].t_s, 0.1);
  EXPECT_DOUBLE_EQ(pairs.gt[2].t_s, 0.2);
  EXPECT_EQ(Associate(gt, est, 0.0001).est.size(), 1u);  // only the exact 0.1
}

TEST(TrajectoryMetrics, StatisticsFollowNumpy) {
  const ErrorStatistics s = Statistics({4.0, 1.0, 3.0, 2.0});
  EXPECT_EQ(s.count, 4);
  EXPECT_DOUBLE_EQ(s.mean, 2.5);
  EXPECT_DOUBLE_EQ(s.median, 2.5);  // the mean of the middle two
  EXPECT_DOUBLE_EQ(s.rmse, std::sqrt(7.5));
  EXPECT_DOUBLE_EQ(s.std, std::sqrt(1.25));  // over n, numpy's default
  EXPECT_DOUBLE_EQ(s.min, 1.0);
  EXPECT_DOUBLE_EQ(s.max, 4.0);
}

class TrajectoryFile : public ::testing::Test {
 protected:
  std::string Write(const std::string& name, const std::string& text) {
    const std::string path = (std::filesystem::temp_directory_path() / ("murk_traj_" + name)).string();
    std::ofstream(path) << text;
    return path;
  }
  std::string ErrorOf(const std::string& path) {
    try {
      ReadTrajectory(path);
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "";
  }
};

TEST_F(TrajectoryFile, TumAndEurocGiveTheSamePoses) {
  const Trajectory tum = ReadTrajectory(Write("a.tum", "# timestamp tx ty tz qx qy qz qw\n"
                                                       "1.5 1 2 3 0 0 0.6 0.8\n2.0 4 5 6 0 0 0 1\n"));
  const Trajectory euroc = ReadTrajectory(Write("a.csv", "#timestamp [ns],p_x,p_y,p_z,q_w,q_x,q_y,q_z,v_x\n"
                                                         "1500000000,1,2,3,0.8,0,0,0.6,9\n2000000000,4,5,6,1,0,0,0,9\n"));
  ASSERT_EQ(tum.size(), 2u);
  ASSERT_EQ(euroc.size(), 2u);
  for (std::size_t k = 0; k < 2; ++k) {
    EXPECT_NEAR(tum[k].t_s, euroc[k].t_s, 1e-9);
    EXPECT_EQ(tum[k].p, euroc[k].p);
    EXPECT_NEAR(tum[k].q.angularDistance(euroc[k].q), 0.0, 1e-12);
  }
  EXPECT_NEAR(tum[0].q.z(), 0.6, 1e-12);
}

TEST_F(TrajectoryFile, BadLinesNameTheFileAndLine) {
  const std::string short_line = Write("short.tum", "1 2 3 4 0 0 0 1\n2 2 3\n");
  EXPECT_EQ(ErrorOf(short_line), short_line + ":2: expected 8 numbers (TUM: t tx ty tz qx qy qz qw), got 3");
  const std::string backwards = Write("back.tum", "# h\n2 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_EQ(ErrorOf(backwards), backwards + ":3: time stamps must increase");
  const std::string repeated = Write("repeat.tum", "1 0 0 0 0 0 0 1\n1 0 0 0 0 0 0 1\n");
  EXPECT_EQ(ErrorOf(repeated), repeated + ":2: time stamps must increase");
  const std::string gap = Write("gap.csv", "1000,1,2,,3,1,0,0,0\n");
  EXPECT_EQ(ErrorOf(gap), gap + ":1: expected 8 numbers (EuRoC: t[ns],px,py,pz,qw,qx,qy,qz), got 3");
  const std::string tum_commas = Write("commas.csv", "1.5,1,2,3,0,0,0,1\n");
  EXPECT_EQ(ErrorOf(tum_commas),
            tum_commas + ":1: an EuRoC time stamp is whole nanoseconds (a TUM file has spaces, not commas)");
  const std::string zero_q = Write("zero.csv", "1,0,0,0,0,0,0,0\n");
  EXPECT_EQ(ErrorOf(zero_q), zero_q + ":1: not a pose (a zero quaternion or a non-finite value)");
  const std::string empty = Write("empty.tum", "# nothing\n");
  EXPECT_EQ(ErrorOf(empty), empty + ": no pose in the trajectory file");
  EXPECT_NE(ErrorOf("/nonexistent/x.tum").find("cannot read"), std::string::npos);
}

TEST(PositionNees, ClosedFormAndUndefinedAtTheGauge) {
  const Eigen::Matrix3d P = Eigen::Vector3d(0.01, 0.04, 0.09).asDiagonal();  // σ 0.1, 0.2, 0.3 m
  EXPECT_NEAR(PositionNees({0.1, 0.4, -0.3}, Eigen::Vector3d::Zero(), P), 1.0 + 4.0 + 1.0, 1e-12);
  // At the take-off the position is the gauge: σ of 0.35 µm and 0.2 mm of
  // settling would be a NEES of 3.6e5; it is not defined.
  EXPECT_TRUE(std::isnan(PositionNees({0.0, 0.0, 2e-4}, Eigen::Vector3d::Zero(), 1.2e-13 * Eigen::Matrix3d::Identity())));
  EXPECT_TRUE(std::isnan(PositionNees({0.0, 0.0, 2e-4}, Eigen::Vector3d::Zero(), Eigen::Matrix3d::Zero())));
  EXPECT_FALSE(std::isnan(PositionNees({0.0, 0.0, 2e-4}, Eigen::Vector3d::Zero(), 1e-6 * Eigen::Matrix3d::Identity())));
}

}  // namespace
}  // namespace murk
