#include "estimator/feature_candidates.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <opencv2/imgproc.hpp>

namespace murk::estimator {
namespace {

// A grid of white squares on black, slightly blurred as a lens would (FAST's
// non-maximum suppression drops ties of a perfectly sharp synthetic image).
cv::Mat Squares(int type, double scale) {
  cv::Mat img(240, 320, CV_8U, cv::Scalar(20));
  for (int y = 20; y < 220; y += 40)
    for (int x = 20; x < 300; x += 40) cv::rectangle(img, cv::Rect(x, y, 18, 18), cv::Scalar(220), cv::FILLED);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  cv::Mat out;
  img.convertTo(out, type, scale, type == CV_16U ? 500.0 : 0.0);
  return out;
}

TEST(Corners, OnlyInsideTheMaskTaggedAndBucketed) {
  CornerParams p;
  p.per_bucket = 2;
  cv::Mat mask = cv::Mat::zeros(240, 320, CV_8U);
  mask(cv::Rect(0, 0, 160, 240)).setTo(255);  // left half only
  const auto corners = DetectCorners(Squares(CV_8U, 1.0), mask, p, CameraId::kVisible);
  ASSERT_GT(corners.size(), 10u);
  std::vector<int> per_bucket(p.bucket_cols * p.bucket_rows, 0);
  for (const auto& c : corners) {
    EXPECT_LT(c.uv.x, 160.0f);
    EXPECT_EQ(c.camera, CameraId::kVisible);
    EXPECT_GE(c.score, p.min_score);
    ++per_bucket[static_cast<int>(c.uv.y * p.bucket_rows / 240) * p.bucket_cols +
                 static_cast<int>(c.uv.x * p.bucket_cols / 320)];
  }
  for (int n : per_bucket) EXPECT_LE(n, p.per_bucket);
  for (std::size_t i = 1; i < corners.size(); ++i) EXPECT_GE(corners[i - 1].score, corners[i].score);
}

TEST(Corners, FourteenBitImagesGiveTheSameCornersAsEightBit) {
  const CornerParams p;
  const auto vis = DetectCorners(Squares(CV_8U, 1.0), cv::Mat(), p, CameraId::kVisible);
  const auto thr = DetectCorners(Squares(CV_16U, 40.0), cv::Mat(), p, CameraId::kThermal);
  ASSERT_GT(thr.size(), 10u);
  ASSERT_EQ(thr.size(), vis.size());
  for (const auto& t : thr) {
    double nearest = 1e9;
    for (const auto& v : vis)
      nearest = std::min(nearest, static_cast<double>(std::hypot(t.uv.x - v.uv.x, t.uv.y - v.uv.y)));
    EXPECT_LE(nearest, 1.0);
  }
}

// A room whose texture spans 20 counts beside a radiator 1000 counts
// hotter: the room must still give corners (a linear stretch over the frame's
// range left it 5 grey levels, under FAST's threshold).
TEST(Corners, AFaintThermalTextureBesideAHotObjectGivesCorners) {
  cv::Mat counts;
  Squares(CV_8U, 1.0).convertTo(counts, CV_16U, 20.0 / 200.0, 8000.0);
  counts(cv::Rect(200, 60, 100, 120)).setTo(9000);
  const auto corners = DetectCorners(counts, cv::Mat(), CornerParams{}, CameraId::kThermal);
  int in_room = 0;
  for (const auto& c : corners) in_room += c.uv.x < 180.0f;
  EXPECT_GE(in_room, 10) << corners.size() << " corners";
}

TEST(Corners, BestAcrossCamerasKeepsTheHighestScoresOfBoth) {
  CornerParams p;
  p.max_candidates = 3;
  const std::vector<CornerCandidate> vis = {{CameraId::kVisible, {1, 1}, 50}, {CameraId::kVisible, {2, 2}, 10}};
  const std::vector<CornerCandidate> thr = {{CameraId::kThermal, {3, 3}, 40}, {CameraId::kThermal, {4, 4}, 30}};
  const auto best = BestAcrossCameras({vis, thr}, p);
  ASSERT_EQ(best.size(), 3u);
  EXPECT_EQ(best[0].camera, CameraId::kVisible);
  EXPECT_EQ(best[1].camera, CameraId::kThermal);
  EXPECT_EQ(best[2].camera, CameraId::kThermal);
  EXPECT_EQ(best[2].score, 30);
}

TEST(Corners, ShiTomasiIsZeroOnFlatAndOnAnEdgeHighOnACornerOnEveryLevelRange) {
  for (const auto& [first, last] : {std::pair{0, 0}, std::pair{1, 2}}) {
    CornerParams p;
    p.first_level = first;
    p.last_level = last;
    cv::Mat img(80, 80, CV_8U, cv::Scalar(50));
    EXPECT_NEAR(ShiTomasiScores(img, {{40, 40}}, p)[0], 0.0, 1e-12);
    img(cv::Rect(40, 0, 40, 80)).setTo(200);  // a vertical edge
    EXPECT_NEAR(ShiTomasiScores(img, {{40, 40}}, p)[0], 0.0, 1e-9);
    cv::Mat corner(80, 80, CV_8U, cv::Scalar(50));
    corner(cv::Rect(40, 40, 40, 40)).setTo(200);
    EXPECT_GT(ShiTomasiScores(corner, {{40, 40}}, p)[0], 100.0) << "levels " << first << ".." << last;
  }
}

// A single bright pixel (a dust grain) passes the score threshold on the
// full image, but on the levels the filter tracks it is averaged away, while
// a real corner keeps its score.
TEST(Corners, AOnePixelSpeckleLosesToARealCornerOnTheTrackingLevels) {
  cv::Mat speckle(80, 80, CV_8U, cv::Scalar(50));
  speckle.at<std::uint8_t>(40, 40) = 200;
  cv::Mat corner(80, 80, CV_8U, cv::Scalar(50));
  corner(cv::Rect(40, 40, 40, 40)).setTo(200);
  CornerParams full, tracking;
  full.first_level = full.last_level = 0;
  const double speckle_full = ShiTomasiScores(speckle, {{40, 40}}, full)[0];
  const double corner_full = ShiTomasiScores(corner, {{40, 40}}, full)[0];
  const double speckle_tracking = ShiTomasiScores(speckle, {{40, 40}}, tracking)[0];
  const double corner_tracking = ShiTomasiScores(corner, {{40, 40}}, tracking)[0];
  std::printf("level 0: speckle %.0f corner %.0f; levels 1-2: speckle %.1f corner %.0f\n", speckle_full,
              corner_full, speckle_tracking, corner_tracking);
  EXPECT_GT(speckle_full, tracking.min_score);
  EXPECT_LT(speckle_tracking, tracking.min_score);
  EXPECT_GT(corner_tracking, 10.0 * tracking.min_score);
}

TEST(Corners, ACornerSeenOnTwoLevelsIsOneCandidate) {
  CornerParams p;
  p.min_distance_px = 8.0;
  cv::Mat img(120, 120, CV_8U, cv::Scalar(30));
  img(cv::Rect(60, 60, 60, 60)).setTo(220);
  cv::GaussianBlur(img, img, cv::Size(0, 0), 1.0);
  const auto corners = DetectCorners(img, cv::Mat(), p, CameraId::kVisible);
  ASSERT_EQ(corners.size(), 1u);
  const float one_pixel_of_the_last_level = static_cast<float>(1 << p.last_level);
  EXPECT_NEAR(corners[0].uv.x, 60.0f, one_pixel_of_the_last_level);
  EXPECT_NEAR(corners[0].uv.y, 60.0f, one_pixel_of_the_last_level);
}

}  // namespace
}  // namespace murk::estimator
