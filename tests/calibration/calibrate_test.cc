// calibration/: the projection models against closed forms and their
// automatic Jacobians against finite differences, the target layout and
// file errors, and synthetic calibrations (a known target through a known
// camera, with noise) that must come back within tight bounds.
#include <gtest/gtest.h>

#include <ceres/jet.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>

#include <opencv2/calib3d.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "../estimator/jacobian_check.h"
#include "models/camera_model.h"
#include "models/params.h"
#include "calibration/image_set.h"
#include "calibration/opencv_calibration.h"
#include "calibration/transform_point.h"
#include "calibration/rig_calibration.h"
#include "calibration/target.h"

namespace murk::calibration {
namespace {

namespace fs = std::filesystem;

// EuRoC's cam0, as published (radtan), and an equidistant lens like it.
constexpr std::array<double, 4> kK{458.654, 457.296, 367.215, 248.375};
constexpr std::array<double, 4> kRadTan{-0.28340811, 0.07395907, 0.00019359, 1.76187114e-05};
constexpr std::array<double, 4> kEquidistant{-0.0125, 0.045, -0.052, 0.018};

Eigen::Vector2d ProjectD(DistortionModel m, const std::array<double, 4>& k, const std::array<double, 4>& d,
                         const Eigen::Vector3d& p) {
  Eigen::Vector2d uv;
  EXPECT_TRUE(ProjectPoint(m, k.data(), d.data(), p.data(), uv.data()));
  return uv;
}

TEST(Projection, RadTanIsMurksCameraModel) {
  CameraIntrinsics in;
  in.width = 752;
  in.height = 480;
  in.fx = kK[0], in.fy = kK[1], in.cx = kK[2], in.cy = kK[3];
  in.k1 = kRadTan[0], in.k2 = kRadTan[1], in.p1 = kRadTan[2], in.p2 = kRadTan[3];
  const CameraModel model(in);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, -0.05, 1.0), Eigen::Vector3d(-0.4, 0.3, 1.2),
                                   Eigen::Vector3d(0.0, 0.0, 2.0), Eigen::Vector3d(0.6, 0.35, 1.0)}) {
    Eigen::Vector2d expected;
    ASSERT_TRUE(model.Project(p, &expected));
    EXPECT_LT((ProjectD(DistortionModel::kRadTan, kK, kRadTan, p) - expected).norm(), 1e-9) << p.transpose();
  }
}

TEST(Projection, EquidistantIsOpenCvFisheye) {
  const cv::Matx33d K(kK[0], 0, kK[2], 0, kK[1], kK[3], 0, 0, 1);
  const cv::Vec4d D(kEquidistant[0], kEquidistant[1], kEquidistant[2], kEquidistant[3]);
  for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.1, -0.05, 1.0), Eigen::Vector3d(-0.9, 0.7, 1.0),
                                   Eigen::Vector3d(1e-10, -2e-10, 1.0), Eigen::Vector3d(0.6, 0.35, 1.0)}) {
    std::vector<cv::Point2d> uv;
    cv::fisheye::projectPoints(std::vector<cv::Point3d>{{p.x(), p.y(), p.z()}}, uv, cv::Vec3d(0, 0, 0),
                               cv::Vec3d(0, 0, 0), K, D);
    const Eigen::Vector2d ours = ProjectD(DistortionModel::kEquidistant, kK, kEquidistant, p);
    EXPECT_NEAR(ours.x(), uv[0].x, 1e-9) << p.transpose();
    EXPECT_NEAR(ours.y(), uv[0].y, 1e-9) << p.transpose();
  }
}

TEST(Projection, BehindTheCameraIsRefused) {
  const Eigen::Vector3d p(0.1, 0.1, -1.0);
  Eigen::Vector2d uv(7, 7);
  EXPECT_FALSE(ProjectPoint(DistortionModel::kRadTan, kK.data(), kRadTan.data(), p.data(), uv.data()));
  EXPECT_EQ(uv, Eigen::Vector2d(7, 7));
}

// The Jacobian Ceres takes (ceres::Jet through Project) of uv by
// [k, d, p_C], against central differences.
TEST(Projection, AutomaticJacobianMatchesFiniteDifferences) {
  using Jet = ceres::Jet<double, 11>;
  for (const DistortionModel m : {DistortionModel::kRadTan, DistortionModel::kEquidistant}) {
    const std::array<double, 4>& d0 = m == DistortionModel::kRadTan ? kRadTan : kEquidistant;
    Eigen::Matrix<double, 11, 1> x0;
    x0 << kK[0], kK[1], kK[2], kK[3], d0[0], d0[1], d0[2], d0[3], 0.3, -0.2, 1.1;
    Jet x[11];
    for (int i = 0; i < 11; ++i) x[i] = Jet(x0[i], i);
    Jet uv[2];
    ASSERT_TRUE(ProjectPoint(m, x, x + 4, x + 8, uv));
    Eigen::MatrixXd J(2, 11);
    J.row(0) = uv[0].v.transpose();
    J.row(1) = uv[1].v.transpose();
    const auto f = [&](const Eigen::VectorXd& delta) {
      const Eigen::VectorXd xs = x0 + delta;
      Eigen::Vector2d a, b;
      ProjectPoint(m, x0.data(), x0.data() + 4, x0.data() + 8, b.data());
      ProjectPoint(m, xs.data(), xs.data() + 4, xs.data() + 8, a.data());
      return Eigen::VectorXd(a - b);
    };
    estimator::testing::ExpectJacobianMatchesFiniteDifference(NameOfValue(m), f, J, 1e-6, 1e-6);
  }
}

TEST(Target, AprilGridLayoutIsKalibrs) {
  Target t;  // 6×6, 0.088 m, spacing 0.3: pitch 0.1144 m
  EXPECT_EQ(t.corner_count(), 144);
  EXPECT_LT((t.Point(0) - Eigen::Vector3d(0, 0, 0)).norm(), 1e-12);
  EXPECT_LT((t.Point(1) - Eigen::Vector3d(0.088, 0, 0)).norm(), 1e-12);
  EXPECT_LT((t.Point(2) - Eigen::Vector3d(0.088, 0.088, 0)).norm(), 1e-12);
  EXPECT_LT((t.Point(3) - Eigen::Vector3d(0, 0.088, 0)).norm(), 1e-12);
  // Tag 7: row 1, column 1.
  EXPECT_LT((t.Point(4 * 7) - Eigen::Vector3d(0.1144, 0.1144, 0)).norm(), 1e-12);
  EXPECT_LT((t.Point(4 * 35 + 2) - Eigen::Vector3d(5 * 0.1144 + 0.088, 5 * 0.1144 + 0.088, 0)).norm(), 1e-12);
}

// GrowQuad against its closed forms: a (2r+1)² max filter moves an
// axis-aligned square's corners by (±r, ±r) and a diamond's by 2r along
// its axes (its edges, normals (±1, ±1)/√2, move by r·√2).
TEST(Target, GrowQuadMovesEdgesAsTheMaxFilter) {
  const std::vector<Eigen::Vector2d> square{{10, 30}, {30, 30}, {30, 10}, {10, 10}};
  const std::vector<Eigen::Vector2d> grown_square = GrowQuad(square, 1.5);
  const std::vector<Eigen::Vector2d> want_square{{8.5, 31.5}, {31.5, 31.5}, {31.5, 8.5}, {8.5, 8.5}};
  const std::vector<Eigen::Vector2d> diamond{{0, -5}, {5, 0}, {0, 5}, {-5, 0}};
  const std::vector<Eigen::Vector2d> grown_diamond = GrowQuad(diamond, 1.0);
  const std::vector<Eigen::Vector2d> want_diamond{{0, -7}, {7, 0}, {0, 7}, {-7, 0}};
  for (int i = 0; i < 4; ++i) {
    EXPECT_LT((grown_square[i] - want_square[i]).norm(), 1e-12) << i;
    EXPECT_LT((grown_diamond[i] - want_diamond[i]).norm(), 1e-12) << i;
  }
  // Growing by −r undoes growing by r (a general convex quad).
  const std::vector<Eigen::Vector2d> quad{{3, 2}, {40, 7}, {35, 33}, {5, 28}};
  const std::vector<Eigen::Vector2d> back = GrowQuad(GrowQuad(quad, 1.0), -1.0);
  for (int i = 0; i < 4; ++i) EXPECT_LT((back[i] - quad[i]).norm(), 1e-9) << i;
}

// Spread: collinear corners (the two lower corners of a row of tags, as an
// image edge leaves them) have none, so Detect returns no view; one whole
// tag spreads s/2 each way.
TEST(Target, SpreadOfCollinearCornersIsZero) {
  const Target t;  // tag 0.088 m
  Detection row, tag;
  for (int i = 0; i < 6; ++i)
    for (const int j : {0, 1}) row.ids.push_back(4 * i + j);
  row.uv.resize(row.ids.size());
  tag.ids = {28, 29, 30, 31};
  tag.uv.resize(4);
  EXPECT_LT(Spread(t, row), 1e-12);
  EXPECT_NEAR(Spread(t, tag), 0.044, 1e-12);
  EXPECT_EQ(t.FeatureSize(), 0.088);
}

std::string WriteFile(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / ("murk_calibrate_test_" + name);
  std::ofstream(p) << text;
  return p.string();
}

std::string TargetError(const std::string& text) {
  const std::string path = WriteFile("target.yaml", text);
  try {
    ReadTarget(path);
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Target, FilesAreReadAndTheirErrorsNamed) {
  const Target t = ReadTarget(WriteFile("good.yaml", "target_type: 'checkerboard'\ntargetCols: 7\ntargetRows: 5\n"
                                                     "rowSpacingMeters: 0.04\ncolSpacingMeters: 0.05\n"));
  EXPECT_EQ(t.type, Target::Type::kCheckerboard);
  EXPECT_LT((t.Point(8) - Eigen::Vector3d(0.05, 0.04, 0)).norm(), 1e-12);
  EXPECT_NE(TargetError("target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSpacing: 0.3\n").find("target.yaml: tagSize: missing"),
            std::string::npos);
  EXPECT_NE(TargetError("target_type: aprilgrid\ntagCols: 6\ntagRows: -6\ntagSize: 0.1\ntagSpacing: 0.3\n")
                .find("target.yaml:3: tagRows: must be > 0"),
            std::string::npos);
  EXPECT_NE(TargetError("target_type: aprilgrid\ntagCols: 6\ntagRows: 6\ntagSize: 0.1\ntagSpacing: 0.3\nfoo: 1\n")
                .find("target.yaml:6: foo: unknown key"),
            std::string::npos);
  EXPECT_NE(TargetError("target_type: circles\n").find("target.yaml:1: target_type: 'circles'"), std::string::npos);
  EXPECT_NE(TargetError("tagCols: 6\n").find("target.yaml: target_type: missing"), std::string::npos);
  for (const char* name : {"good.yaml", "target.yaml"}) fs::remove(fs::temp_directory_path() / ("murk_calibrate_test_" + std::string(name)));
}

// A drawn checkerboard (8 × 6 squares of 40 px, slightly blurred): all 7 × 5
// inner corners, at the squares' meeting points to 0.05 px, their ids in
// the board's order (one homography maps the target's points onto them).
TEST(Target, CheckerboardCornersAreFoundInOrder) {
  cv::Mat grey(480, 640, CV_8UC1, cv::Scalar(255));
  for (int r = 0; r < 6; ++r)
    for (int c = 0; c < 8; ++c)
      if ((r + c) % 2 == 0) cv::rectangle(grey, cv::Rect(100 + 40 * c, 80 + 40 * r, 40, 40), cv::Scalar(0), cv::FILLED);
  cv::GaussianBlur(grey, grey, cv::Size(5, 5), 1.0);
  Target t;
  t.type = Target::Type::kCheckerboard;
  t.cols = 7;
  t.rows = 5;
  t.col_spacing_m = t.row_spacing_m = 0.04;
  const Detection d = Detect(t, grey);
  ASSERT_EQ(d.size(), 35u);
  std::vector<cv::Point2f> board, image;
  for (std::size_t i = 0; i < d.size(); ++i) {
    // A corner where four squares meet: between pixels 139 and 140, … (centres at integers).
    const double u = d.uv[i].x() - 139.5, v = d.uv[i].y() - 119.5;
    EXPECT_NEAR(u / 40.0, std::round(u / 40.0), 0.05 / 40.0) << "corner " << i << " u " << d.uv[i].x();
    EXPECT_NEAR(v / 40.0, std::round(v / 40.0), 0.05 / 40.0) << "corner " << i << " v " << d.uv[i].y();
    const Eigen::Vector3d p = t.Point(d.ids[i]);
    board.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()));
    image.emplace_back(static_cast<float>(d.uv[i].x()), static_cast<float>(d.uv[i].y()));
  }
  const cv::Mat H = cv::findHomography(board, image);
  std::vector<cv::Point2f> mapped;
  cv::perspectiveTransform(board, mapped, H);
  for (std::size_t i = 0; i < mapped.size(); ++i) EXPECT_LT(cv::norm(mapped[i] - image[i]), 0.1) << "corner " << i;
}

// An EuRoC ASL layout (mav0/camN/data.csv and data/) and an image folder
// (camN/*.png in numeric order of the stems); a data.csv naming a missing
// image is refused naming its line.
TEST(ImageSet, ReadsEurocAndImageFolders) {
  const fs::path root = fs::temp_directory_path() / "murk_calibrate_test_images";
  fs::remove_all(root);
  fs::create_directories(root / "asl" / "mav0" / "cam1" / "data");
  fs::create_directories(root / "folder" / "cam0");
  std::ofstream(root / "asl" / "mav0" / "cam1" / "data.csv")
      << "#timestamp [ns],filename\n1403715273262142976,1403715273262142976.png\n"
      << "1403715273312143104,1403715273312143104.png\n";
  for (const char* f : {"1403715273262142976.png", "1403715273312143104.png"})
    std::ofstream(root / "asl" / "mav0" / "cam1" / "data" / f) << "x";
  for (const char* f : {"10.jpg", "2.jpg", "1.png", "notes.txt"}) std::ofstream(root / "folder" / "cam0" / f) << "x";

  const std::vector<ImageFile> asl = ListImages((root / "asl").string(), "cam1");
  ASSERT_EQ(asl.size(), 2u);
  EXPECT_EQ(asl[0].key, "1403715273262142976");
  EXPECT_EQ(asl[1].path, (root / "asl" / "mav0" / "cam1" / "data" / "1403715273312143104.png").string());
  EXPECT_EQ(asl[1].stamp_ns, std::optional<std::int64_t>(1403715273312143104));
  const std::vector<ImageFile> folder = ListImages((root / "folder").string(), "cam0");
  ASSERT_EQ(folder.size(), 3u);
  EXPECT_EQ(folder[0].key, "1");
  EXPECT_FALSE(folder[0].stamp_ns.has_value());  // a file named 1.png is not a time stamp
  EXPECT_EQ(folder[1].key, "2");
  EXPECT_EQ(folder[2].key, "10");

  std::ofstream(root / "asl" / "mav0" / "cam1" / "data.csv", std::ios::app) << "1403715273362142976,gone.png\n";
  try {
    ListImages((root / "asl").string(), "cam1");
    ADD_FAILURE() << "a missing image was accepted";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("data.csv:4: "), std::string::npos) << e.what();
  }
  fs::remove_all(root);
}

// A thermal camera's 16-bit counts become the negative 8-bit image (the warm
// pattern black), stretched between their 0.5 % and 99.5 % quantiles, where
// OpenCV's IMREAD_GRAYSCALE would keep the top byte: 31 and 34 here.
TEST(ImageSet, SixteenBitCountsAreStretchedToANegative) {
  cv::Mat counts(100, 100, CV_16UC1, cv::Scalar(8130));  // the white face, 25 C
  counts(cv::Rect(0, 0, 50, 100)).setTo(8780);            // the heated pattern, 45 C
  counts.at<uint16_t>(0, 0) = 16383;                      // a few hot and cold pixels lie
  counts.at<uint16_t>(99, 99) = 0;                        // beyond the quantiles: saturated
  const cv::Mat grey = StretchToGrey8(counts);
  ASSERT_EQ(grey.type(), CV_8UC1);
  EXPECT_EQ(grey.at<uint8_t>(50, 10), 0);
  EXPECT_EQ(grey.at<uint8_t>(50, 90), 255);
  EXPECT_EQ(grey.at<uint8_t>(0, 0), 0);
  EXPECT_EQ(grey.at<uint8_t>(99, 99), 255);

  const fs::path png = fs::temp_directory_path() / "murk_calibrate_test_counts.png";
  ASSERT_TRUE(cv::imwrite(png.string(), counts));
  EXPECT_EQ(cv::norm(ReadGrey8(png.string()), grey, cv::NORM_INF), 0.0);
  EXPECT_LE(cv::norm(cv::imread(png.string(), cv::IMREAD_GRAYSCALE), cv::NORM_INF), 64.0);
  fs::remove(png);
}

// ---- synthetic calibrations ----------------------------------------------------

// Views of the 6×6 AprilGrid from 0.5–1.3 m, tilted up to ±40°, placed
// across the image; each corner with Gaussian noise of `noise_px` per axis.
struct Synthetic {
  std::vector<Eigen::Isometry3d> T_C0_T;
  std::vector<std::vector<Detection>> views;  // per camera, per frame (may be empty)
};

Synthetic MakeViews(const Target& target, const std::vector<CameraParams>& cams,
                    const std::vector<Eigen::Isometry3d>& T_C0_C, int frames, double noise_px, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::normal_distribution<double> noise(0.0, noise_px);
  Synthetic s;
  s.views.resize(cams.size());
  const Eigen::Vector3d centre = 0.5 * (target.Point(0) + target.Point(target.corner_count() - 2));
  while (static_cast<int>(s.T_C0_T.size()) < frames) {
    const double z = 0.9 + 0.4 * u(rng);
    const Eigen::Vector3d p_C_centre(0.35 * z * u(rng), 0.25 * z * u(rng), z);
    const Eigen::Matrix3d R = (Eigen::AngleAxisd(0.7 * u(rng), Eigen::Vector3d::UnitX()) *
                               Eigen::AngleAxisd(0.7 * u(rng), Eigen::Vector3d::UnitY()) *
                               Eigen::AngleAxisd(0.3 * u(rng), Eigen::Vector3d::UnitZ()))
                                  .toRotationMatrix();
    Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
    T.linear() = R;
    T.translation() = p_C_centre - R * centre;
    std::vector<Detection> frame(cams.size());
    bool enough = true;
    for (std::size_t c = 0; c < cams.size(); ++c) {
      const Eigen::Isometry3d T_C_T = T_C0_C[c].inverse() * T;
      for (int id = 0; id < target.corner_count(); ++id) {
        const Eigen::Vector3d p_C = T_C_T * target.Point(id);
        Eigen::Vector2d uv;
        if (!ProjectPoint(cams[c].model, cams[c].k.data(), cams[c].d.data(), p_C.data(), uv.data())) continue;
        if (uv.x() < 5 || uv.y() < 5 || uv.x() > cams[c].width - 6 || uv.y() > cams[c].height - 6) continue;
        frame[c].ids.push_back(id);
        frame[c].uv.push_back(uv + Eigen::Vector2d(noise(rng), noise(rng)));
      }
      enough = enough && frame[c].size() >= 40;
    }
    if (!enough) continue;
    s.T_C0_T.push_back(T);
    for (std::size_t c = 0; c < cams.size(); ++c) s.views[c].push_back(frame[c]);
  }
  return s;
}

CameraParams Camera(DistortionModel m) {
  return {m, 752, 480, kK, m == DistortionModel::kRadTan ? kRadTan : kEquidistant};
}

// The problem of one camera from OpenCV's start, as `murk calibrate intrinsics` builds it.
RigProblem MonoProblem(const Target& target, const Synthetic& s, DistortionModel m) {
  const OpenCvCalibration ocv = CalibrateWithOpenCv(target, s.views[0], 752, 480);
  RigProblem p;
  p.cameras = {ocv.camera};
  p.cameras[0].model = m;
  if (m == DistortionModel::kEquidistant) p.cameras[0].d = {0, 0, 0, 0};
  p.T_C0_C = {Eigen::Isometry3d::Identity()};
  p.T_C0_T = ocv.T_C_T;
  for (std::size_t f = 0; f < s.views[0].size(); ++f)
    for (std::size_t i = 0; i < s.views[0][f].size(); ++i)
      p.observations.push_back({static_cast<int>(f), 0, s.views[0][f].ids[i], s.views[0][f].uv[i]});
  return p;
}

void ExpectRecovered(const CameraParams& truth, const RigSolution& s, std::size_t c, double noise_px) {
  const CameraParams& est = s.cameras[c];
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(est.k[i], truth.k[i], 0.3) << NameOfValue(truth.model) << " k[" << i << "]";
    EXPECT_LE(std::abs(est.k[i] - truth.k[i]), 4.0 * s.sigma_camera[c][i]) << NameOfValue(truth.model) << " k[" << i << "]";
    EXPECT_LE(std::abs(est.d[i] - truth.d[i]), 4.0 * s.sigma_camera[c][4 + i]) << NameOfValue(truth.model) << " d[" << i << "]";
    EXPECT_GT(s.sigma_camera[c][i], 0.0);
  }
  // |r| of 2-D Gaussian noise: RMS σ·√2, a little less for the fitted parameters.
  EXPECT_NEAR(s.rms_px, noise_px * std::sqrt(2.0), 0.1 * noise_px);
}

TEST(SyntheticCalibration, RecoversRadTanCamera) {
  const Target target;
  const CameraParams truth = Camera(DistortionModel::kRadTan);
  const Synthetic s = MakeViews(target, {truth}, {Eigen::Isometry3d::Identity()}, 30, 0.2, 1);
  const RigSolution sol = SolveRig(target, MonoProblem(target, s, DistortionModel::kRadTan));
  EXPECT_TRUE(sol.converged);
  ExpectRecovered(truth, sol, 0, 0.2);
}

TEST(SyntheticCalibration, RecoversEquidistantCameraFromRadTanStart) {
  const Target target;
  const CameraParams truth = Camera(DistortionModel::kEquidistant);
  const Synthetic s = MakeViews(target, {truth}, {Eigen::Isometry3d::Identity()}, 30, 0.2, 2);
  const RigSolution sol = SolveRig(target, MonoProblem(target, s, DistortionModel::kEquidistant));
  ExpectRecovered(truth, sol, 0, 0.2);
}

TEST(SyntheticCalibration, OutliersAreRemoved) {
  const Target target;
  const CameraParams truth = Camera(DistortionModel::kRadTan);
  Synthetic s = MakeViews(target, {truth}, {Eigen::Isometry3d::Identity()}, 30, 0.2, 3);
  s.views[0][4].uv[10] += Eigen::Vector2d(6.0, -4.0);  // a mislocated corner
  s.views[0][9].uv[3] += Eigen::Vector2d(-5.0, 0.0);
  const RigProblem p = MonoProblem(target, s, DistortionModel::kRadTan);
  const RigSolution sol = SolveRig(target, p);
  int outliers = 0;
  for (std::size_t i = 0; i < p.observations.size(); ++i) {
    if (sol.inlier[i]) continue;
    ++outliers;
    EXPECT_TRUE((p.observations[i].frame == 4 || p.observations[i].frame == 9) && sol.residual_px[i].norm() > 3.0)
        << "observation " << i << " frame " << p.observations[i].frame << " |r| " << sol.residual_px[i].norm();
  }
  EXPECT_GE(outliers, 2);
  EXPECT_LE(outliers, 6);  // the two, and at most a few of the noise's tail
  ExpectRecovered(truth, sol, 0, 0.2);
}

// The pose of a known camera from one view (calibrate imu's target poses):
// both models, corners with 0.2 px of noise and three of them 8 px off.
TEST(SolveTargetPose, RecoversThePoseAndDropsOutliers) {
  const Target target;
  for (const DistortionModel m : {DistortionModel::kRadTan, DistortionModel::kEquidistant}) {
    const CameraParams camera = Camera(m);
    Synthetic s = MakeViews(target, {camera}, {Eigen::Isometry3d::Identity()}, 5, 0.2, 3);
    for (std::size_t f = 0; f < s.T_C0_T.size(); ++f) {
      Detection d = s.views[0][f];
      for (std::size_t i : {3u, 17u, 29u}) d.uv[i] += Eigen::Vector2d(8.0, -5.0);
      double rms = 0.0;
      int outliers = 0;
      const Eigen::Isometry3d T = SolveTargetPose(target, camera, d, &rms, &outliers);
      const Eigen::Isometry3d& truth = s.T_C0_T[f];
      EXPECT_LT(Eigen::AngleAxisd(truth.linear().transpose() * T.linear()).angle() * 180 / M_PI, 0.2) << NameOfValue(m);
      EXPECT_LT((T.translation() - truth.translation()).norm(), 3e-3) << NameOfValue(m);
      EXPECT_EQ(outliers, 3) << NameOfValue(m);
      EXPECT_NEAR(rms, 0.2 * std::sqrt(2.0), 0.08) << NameOfValue(m);
      // The pose is the one of the view without the three: they had no say.
      Detection clean;
      for (std::size_t i = 0; i < d.size(); ++i)
        if (i != 3 && i != 17 && i != 29) clean.ids.push_back(d.ids[i]), clean.uv.push_back(d.uv[i]);
      int clean_outliers = -1;
      const Eigen::Isometry3d T_clean = SolveTargetPose(target, camera, clean, nullptr, &clean_outliers);
      EXPECT_EQ(clean_outliers, 0);
      EXPECT_LT(Eigen::AngleAxisd(T_clean.linear().transpose() * T.linear()).angle(), 1e-5) << NameOfValue(m);  // solver tolerance
      EXPECT_LT((T.translation() - T_clean.translation()).norm(), 1e-5) << NameOfValue(m);
    }
  }
}

TEST(SyntheticCalibration, RecoversStereoExtrinsics) {
  const Target target;
  CameraParams cam1 = Camera(DistortionModel::kRadTan);
  cam1.k = {457.587, 456.134, 379.999, 255.238};
  cam1.d = {-0.28368365, 0.07451284, -0.00010473, -3.55590700e-05};
  const std::vector<CameraParams> truth = {Camera(DistortionModel::kRadTan), cam1};
  Eigen::Isometry3d T_C0_C1 = Eigen::Isometry3d::Identity();
  T_C0_C1.linear() = Eigen::AngleAxisd(0.01, Eigen::Vector3d(0.3, 1.0, -0.2).normalized()).toRotationMatrix();
  T_C0_C1.translation() = Eigen::Vector3d(0.110, -0.0004, 0.0008);
  const Synthetic s = MakeViews(target, truth, {Eigen::Isometry3d::Identity(), T_C0_C1}, 30, 0.2, 4);

  // Start: the cameras off by 2 % and 4 px, no distortion, 1° and 5 mm off.
  RigProblem p;
  p.cameras = truth;
  for (CameraParams& c : p.cameras) {
    c.k = {c.k[0] * 1.02, c.k[1] * 0.98, c.k[2] + 4, c.k[3] - 4};
    c.d = {0, 0, 0, 0};
  }
  Eigen::Isometry3d start = T_C0_C1;
  start.linear() = start.linear() * Eigen::AngleAxisd(0.017, Eigen::Vector3d::UnitY()).toRotationMatrix();
  start.translation() += Eigen::Vector3d(0.005, 0.003, -0.002);
  p.T_C0_C = {Eigen::Isometry3d::Identity(), start};
  p.T_C0_T = s.T_C0_T;
  for (std::size_t c = 0; c < 2; ++c)
    for (std::size_t f = 0; f < s.views[c].size(); ++f)
      for (std::size_t i = 0; i < s.views[c][f].size(); ++i)
        p.observations.push_back({static_cast<int>(f), static_cast<int>(c), s.views[c][f].ids[i], s.views[c][f].uv[i]});
  const RigSolution sol = SolveRig(target, p);
  for (std::size_t c = 0; c < 2; ++c) ExpectRecovered(truth[c], sol, c, 0.2);
  const Eigen::Isometry3d& T = sol.T_C0_C[1];
  const Eigen::Vector3d dt = T.translation() - T_C0_C1.translation();
  EXPECT_LT(dt.norm(), 0.5e-3);
  EXPECT_LT(std::abs(T.translation().norm() - T_C0_C1.translation().norm()), 0.3e-3);
  EXPECT_LT(Eigen::AngleAxisd(T.linear().transpose() * T_C0_C1.linear()).angle(), 0.05 * M_PI / 180);
  const Eigen::Vector3d sigma_t = sol.covariance_T_C0_C[1].bottomRightCorner<3, 3>().diagonal().cwiseSqrt();
  for (int i = 0; i < 3; ++i) EXPECT_LE(std::abs(dt[i]), 4 * sigma_t[i]) << "translation " << i;
}

// The filter flies on whatever the calibrator writes: a calibrated camera
// of either model, as the filter's intrinsics, projects every point to the
// pixel the calibration's own residuals used, and converts back exactly.
TEST(Projection, TheFiltersCameraIsTheCalibratorsCamera) {
  for (const DistortionModel m : {DistortionModel::kRadTan, DistortionModel::kEquidistant}) {
    const CameraParams c = Camera(m);
    const CameraIntrinsics k = ToIntrinsics(c);
    EXPECT_EQ(k.distortion, m);
    const CameraParams back = FromIntrinsics(k);
    EXPECT_EQ(back.k, c.k);
    EXPECT_EQ(back.d, c.d);
    const CameraModel filter(k);
    for (const Eigen::Vector3d& p : {Eigen::Vector3d(0.4, -0.3, 1.0), Eigen::Vector3d(-0.7, 0.45, 1.2),
                                     Eigen::Vector3d(0.0, 0.0, 3.0)}) {
      Eigen::Vector2d uv_filter;
      ASSERT_TRUE(filter.Project(p, &uv_filter)) << NameOfValue(m) << " " << p.transpose();
      EXPECT_LT((uv_filter - ProjectD(m, c.k, c.d, p)).norm(), 1e-9) << NameOfValue(m) << " " << p.transpose();
      EXPECT_LT((filter.Unproject(uv_filter) - p.normalized()).norm(), 1e-9) << NameOfValue(m);
    }
  }
}

}  // namespace
}  // namespace murk::calibration
