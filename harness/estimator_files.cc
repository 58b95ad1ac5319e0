#include "harness/estimator_files.h"

#include <cmath>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace murk {

void WriteTumHeader(std::FILE* f) { std::fputs("# timestamp tx ty tz qx qy qz qw\n", f); }

void WriteTumRow(std::FILE* f, std::int64_t t_ns, const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  std::fprintf(f, "%.9f %.9g %.9g %.9g %.9g %.9g %.9g %.9g\n", ToSeconds(t_ns), p.x(), p.y(), p.z(), q.x(), q.y(),
               q.z(), q.w());
}

void WriteEstimatorCsvHeader(std::FILE* f) {
  std::fputs(
      "#timestamp [ns],camera,suspended,tracked_visible,tracked_thermal,active_visible,active_thermal,"
      "inserted_visible,inserted_thermal,rejected,d_optimality,update_ms,p_x [m],p_y [m],p_z [m],"
      "q_w,q_x,q_y,q_z,v_x [m s^-1],v_y [m s^-1],v_z [m s^-1],sigma_p_x [m],sigma_p_y [m],sigma_p_z [m],"
      "error_p [m],nees_p,pixel_motion [px],zero_velocity,time_offset [ms],sigma_time_offset [ms]\n",
      f);
}

EstimatorFiles::EstimatorFiles(const std::filesystem::path& folder, const EstimatorScore& score)
    : score_(score),
      tum_(OpenForWriting(folder / "estimate.tum")),
      csv_(OpenForWriting(folder / "estimator.csv")),
      log_(OpenForWriting(folder / "estimator.log")) {
  WriteTumHeader(tum_.get());
  WriteEstimatorCsvHeader(csv_.get());
}

void EstimatorFiles::OnEstimate(const Odometry& o, const estimator::Ekf&) {
  WriteTumRow(tum_.get(), o.t_ns, o.p_W_B, o.q_W_B);
}

void EstimatorFiles::OnEvent(const estimator::FilterEvent& e) {
  std::fprintf(log_.get(), "%.6f %s\n", ToSeconds(e.t_ns), e.text.c_str());
}

void EstimatorFiles::OnReport(const estimator::FrameReport& r, const estimator::Ekf&) {
  WriteEstimatorCsvRow(csv_.get(), r, score_.latest_error_m(), score_.latest_nees());
}

void EstimatorFiles::Close() {
  for (File* f : {&tum_, &csv_, &log_}) f->reset();
}

void WriteEstimatorCsvRow(std::FILE* f, const estimator::FrameReport& r, double error_m, double nees) {
  const Odometry& o = r.odometry;
  const Eigen::Matrix3d Pp = o.pose_covariance.topLeftCorner<3, 3>();
  std::fprintf(f,
               "%lld,%s,%d,%d,%d,%d,%d,%d,%d,%d,%.6g,%.4f,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.9g,%.6g,%.6g,%.6g,"
               "%.6g,%.6g,%.6g,%.6g,%.6g,%.4g,%d,%.4f,%.4f\n",
               static_cast<long long>(o.t_ns), NameOf(r.camera), r.suspended ? 1 : 0, r.tracked[0], r.tracked[1],
               r.active[0], r.active[1], r.inserted[0], r.inserted[1], r.rejected, r.d_optimality, r.update_ms,
               o.p_W_B.x(), o.p_W_B.y(), o.p_W_B.z(), o.q_W_B.w(), o.q_W_B.x(), o.q_W_B.y(), o.q_W_B.z(), o.v_W.x(),
               o.v_W.y(), o.v_W.z(), std::sqrt(Pp(0, 0)), std::sqrt(Pp(1, 1)), std::sqrt(Pp(2, 2)), error_m, nees,
               r.pixel_motion_px, r.zero_velocity ? 1 : 0, 1e3 * r.time_offset_s, 1e3 * r.time_offset_sigma_s);
}

std::vector<double> WriteTracksCsv(const std::filesystem::path& path, const std::vector<estimator::TrackRecord>& tracks) {
  File f = OpenForWriting(path);
  std::fputs("camera,id,frames\n", f.get());
  std::vector<double> lengths;
  for (const estimator::TrackRecord& t : tracks) {
    std::fprintf(f.get(), "%s,%ld,%d\n", NameOf(kCameraIds[static_cast<std::size_t>(t.camera)]), t.id, t.frames);
    lengths.push_back(t.frames);
  }
  return lengths;
}

void WriteSampleFrame(const std::filesystem::path& frames_dir, CameraId camera, double t_s, const cv::Mat& view,
                      const cv::Mat& mask) {
  char name[64];
  std::snprintf(name, sizeof name, "%s_%08.3f.png", NameOf(camera), t_s);
  // A few frames a flight: the slowest, smallest PNG (OpenCV's default is
  // the fastest).
  const std::vector<int> smallest = {cv::IMWRITE_PNG_COMPRESSION, 9};
  cv::imwrite((frames_dir / name).string(), view, smallest);
  if (!mask.empty()) cv::imwrite((frames_dir / ("mask_" + std::string(name))).string(), mask, smallest);
}

}  // namespace murk
