// The filter session: it feeds the filter exactly as a caller of the Ekf
// would, restores stamp order within its window, calls its sinks in the
// stated order, and re-initialises after a reset when asked.
#include "estimator/filter_session.h"
#include "models/camera_rig.h"

#include <gtest/gtest.h>

#include <opencv2/imgproc.hpp>
#include <random>
#include <string>
#include <vector>

namespace murk::estimator {
namespace {

const CameraIntrinsics kIntrinsics{320, 240, 250.0, 250.0, 159.5, 119.5, 0.0, 0.0, 0.0, 0.0};

RigCalibration Rig() {
  CameraRig rig;
  rig.visible.intrinsics = rig.thermal.intrinsics = kIntrinsics;
  rig.thermal.enabled = false;
  return rig;
}

EstimatorParams Params() {
  EstimatorParams p;
  p.entropy_mask.enabled = false;
  return p;
}

// A vehicle at rest for `seconds`: IMU at 200 Hz with white noise, images
// at 20 Hz of one smooth texture, or of fresh noise every frame (`random`),
// in stamp order (IMU first on ties).
std::vector<SensorMessage> Stream(double seconds, bool random) {
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  cv::RNG pixels(5);
  cv::Mat texture(kIntrinsics.height, kIntrinsics.width, CV_8U);
  pixels.fill(texture, cv::RNG::UNIFORM, 0, 256);
  cv::GaussianBlur(texture, texture, cv::Size(0, 0), 2.0);
  cv::normalize(texture, texture, 0, 255, cv::NORM_MINMAX);
  std::vector<SensorMessage> out;
  for (int i = 0; i <= static_cast<int>(seconds * 200); ++i) {
    ImuSample s;
    s.t_ns = ToNanoseconds(i / 200.0);
    s.f_B = Eigen::Vector3d(0.0, 0.0, 9.81) + 0.01 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    s.omega_B = 0.001 * Eigen::Vector3d(n(rng), n(rng), n(rng));
    out.emplace_back(s);
    if (i % 10 != 0) continue;
    Image im;
    im.t_ns = s.t_ns;
    im.width = kIntrinsics.width;
    im.height = kIntrinsics.height;
    im.data.resize(static_cast<std::size_t>(im.width * im.height));
    cv::Mat m(im.height, im.width, CV_8U, im.data.data());
    if (random) pixels.fill(m, cv::RNG::UNIFORM, 0, 256);
    else texture.copyTo(m);
    out.emplace_back(im);
  }
  return out;
}

// What a sink saw, one letter per call: M message, E estimate, I IMU,
// V event, R report.
class Trace : public SessionSink {
 public:
  void OnMessage(const SensorMessage&, const Ekf&) override { calls += 'M'; }
  void OnEstimate(const Odometry& o, const Ekf&) override {
    calls += 'E';
    last = o;
  }
  void OnImu(const ImuSample&, const Ekf&) override { calls += 'I'; }
  void OnEvent(const FilterEvent& e) override {
    calls += 'V';
    events.push_back(e.text);
  }
  void OnReport(const FrameReport&, const Ekf&) override {
    calls += 'R';
    ++reports;
  }
  std::string calls;
  std::vector<std::string> events;
  Odometry last;
  int reports{0};
};

TEST(FilterSession, FeedsTheFilterAsADirectCallerWould) {
  const EstimatorParams p = Params();
  const std::vector<SensorMessage> stream = Stream(3.0, false);
  Ekf direct(p.ekf, Rig(), ImuNoiseParams{}, p.entropy_mask, p.corners, Eigen::Vector3d(1, 2, 0), 0.3);
  int direct_reports = 0;
  for (const SensorMessage& m : stream) {
    if (const ImuSample* s = std::get_if<ImuSample>(&m)) direct.AddImu(*s);
    else direct.AddImage(std::get<Image>(m));
    direct_reports += static_cast<int>(direct.TakeReports().size());
  }
  FilterSession session(p, Rig(), ImuNoiseParams{}, Eigen::Vector3d(1, 2, 0), 0.3);
  EXPECT_FALSE(session.Snapshot().initialized);
  Trace trace;
  session.AddSink(&trace);
  for (const SensorMessage& m : stream) session.Push(m);
  ASSERT_TRUE(direct.initialized());
  EXPECT_GT(direct_reports, 20);
  EXPECT_EQ(trace.reports, direct_reports);
  EXPECT_EQ(trace.last.t_ns, direct.Estimate().t_ns);
  EXPECT_EQ(trace.last.p_W_B, direct.Estimate().p_W_B);  // bit for bit
  EXPECT_EQ(session.filter().state().b_g, direct.state().b_g);
  EXPECT_GT(session.cpu_ms(), 0.0);
  const EstimateSnapshot seen = session.Snapshot();
  EXPECT_TRUE(seen.initialized);
  EXPECT_EQ(seen.odometry.p_W_B, direct.Estimate().p_W_B);
  EXPECT_EQ(seen.tracked_landmarks, direct.tracked_last());
  EXPECT_EQ(seen.position_sigma_m, direct.position_sigma_m());
  EXPECT_EQ(seen.resets, direct.resets());
  // Each IMU sample after the start: the message, then the estimate, the
  // sample, and what it brought (events, reports) before the next message.
  int samples = 0;
  for (std::size_t k = trace.calls.find("MEI"); k != std::string::npos; k = trace.calls.find("MEI", k + 1)) {
    const std::size_t next = trace.calls.find_first_not_of("VR", k + 3);
    ASSERT_TRUE(next == std::string::npos || trace.calls[next] == 'M') << trace.calls.substr(k, 12);
    ++samples;
  }
  EXPECT_GT(samples, 300);
  EXPECT_EQ(trace.calls.find("ME", 0), trace.calls.find("MEI", 0)) << "an estimate only after an IMU sample";
}

TEST(FilterSession, AReorderWindowFeedsLateImagesInStampOrderAndDropsWhatIsLater) {
  const EstimatorParams p = Params();
  const std::vector<SensorMessage> stream = Stream(3.0, false);
  FilterSession ordered(p, Rig(), ImuNoiseParams{}, Eigen::Vector3d::Zero(), 0.0);
  for (const SensorMessage& m : stream) ordered.Push(m);
  // Each image arrives 15 ms late, after three IMU samples stamped later.
  SessionOptions live;
  live.reorder_window_ns = ToNanoseconds(0.02);
  FilterSession session(p, Rig(), ImuNoiseParams{}, Eigen::Vector3d::Zero(), 0.0, live);
  std::vector<SensorMessage> late_images;
  for (const SensorMessage& m : stream) {
    if (std::holds_alternative<Image>(m)) {
      late_images.push_back(m);
      continue;
    }
    session.Push(m);
    while (!late_images.empty() && StampOf(late_images.front()) + ToNanoseconds(0.015) <= StampOf(m)) {
      session.Push(late_images.front());
      late_images.erase(late_images.begin());
    }
  }
  for (const SensorMessage& m : late_images) session.Push(m);
  session.Flush();
  EXPECT_EQ(session.dropped_late(), 0);
  EXPECT_EQ(session.filter().Estimate().p_W_B, ordered.filter().Estimate().p_W_B);
  EXPECT_EQ(session.filter().inserted_total(0), ordered.filter().inserted_total(0));
  // A sample older than one already fed is dropped and counted.
  session.Push(stream.front());
  EXPECT_EQ(session.dropped_late(), 1);
}

// New noise every frame: landmarks never survive, the filter resets.
TEST(FilterSession, ReinitializesInMotionAfterEachResetWhenAsked) {
  const std::vector<SensorMessage> stream = Stream(5.0, true);
  for (const bool reinitialize : {false, true}) {
    SessionOptions options;
    options.reinitialize_after_reset = reinitialize;
    FilterSession session(Params(), Rig(), ImuNoiseParams{}, Eigen::Vector3d::Zero(), 0.0, options);
    for (const SensorMessage& m : stream) session.Push(m);
    const Ekf& ekf = session.filter();
    ASSERT_GE(ekf.resets(), 1);
    EXPECT_EQ(ekf.reinitializations(), reinitialize ? ekf.resets() : 0) << "resets " << ekf.resets();
  }
}

}  // namespace
}  // namespace murk::estimator
