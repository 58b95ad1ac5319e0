#include "harness/video_file.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <stdexcept>

namespace murk {
namespace {

namespace fs = std::filesystem;

// Frame k: a gradient, a moving square and text, as a run's panels have.
cv::Mat Frame(int k, cv::Size size) {
  cv::Mat f(size, CV_8UC3);
  for (int y = 0; y < size.height; ++y)
    for (int x = 0; x < size.width; ++x) f.at<cv::Vec3b>(y, x) = cv::Vec3b(x % 256, y % 256, (x + y) % 256);
  cv::rectangle(f, cv::Rect(10 + 4 * k, 20, 40, 40), cv::Scalar(0, 0, 255), cv::FILLED);
  cv::putText(f, "t " + std::to_string(k), cv::Point(8, size.height - 8), cv::FONT_HERSHEY_SIMPLEX, 0.6,
              cv::Scalar(255, 255, 255), 1, cv::LINE_AA);
  return f;
}

class VideoFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("murk_video_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

// An independent reader (OpenCV's FFmpeg capture) gets H.264 back, every
// frame, at the size written (an odd size rounded down to even), close to
// what went in.
TEST_F(VideoFileTest, AnotherReaderDecodesEveryFrameCloseToWhatWasWritten) {
  const cv::Size size(321, 181);  // odd: 4:2:0 needs even
  const std::string path = (dir_ / "v.mp4").string();
  {
    VideoFile video(path, 10.0, size);
    EXPECT_EQ(video.codec(), "libx264");
    for (int k = 0; k < 25; ++k) video.Write(Frame(k, size));
    video.Close();
  }
  cv::VideoCapture in(path);
  ASSERT_TRUE(in.isOpened());
  EXPECT_EQ(static_cast<int>(in.get(cv::CAP_PROP_FOURCC)), cv::VideoWriter::fourcc('a', 'v', 'c', '1'));
  EXPECT_NEAR(in.get(cv::CAP_PROP_FPS), 10.0, 1e-6);
  int frames = 0;
  cv::Mat got;
  double worst_psnr = 1e9;
  while (in.read(got)) {
    ASSERT_EQ(got.size(), cv::Size(320, 180));
    cv::Mat want;
    cv::resize(Frame(frames, size), want, got.size(), 0, 0, cv::INTER_LINEAR);
    worst_psnr = std::min(worst_psnr, cv::PSNR(got, want));
    ++frames;
  }
  EXPECT_EQ(frames, 25);
  std::printf("25 frames of 320 x 180: worst PSNR %.1f dB, %ju bytes\n", worst_psnr,
              static_cast<std::uintmax_t>(fs::file_size(path)));
  EXPECT_GT(worst_psnr, 28.0);
}

// Bad input is refused with the path in the message, and nothing is left
// half-open: a frame of the wrong size, a folder that does not exist, a
// write after closing.
TEST_F(VideoFileTest, BadInputIsRefusedNamingThePath) {
  const std::string path = (dir_ / "v.mp4").string();
  VideoFile video(path, 10.0, cv::Size(64, 48));
  try {
    video.Write(cv::Mat(48, 63, CV_8UC3, cv::Scalar(0)));
    FAIL() << "a frame of the wrong size was taken";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  video.Close();
  EXPECT_THROW(video.Write(cv::Mat(48, 64, CV_8UC3, cv::Scalar(0))), std::runtime_error);
  const std::string nowhere = (dir_ / "missing" / "v.mp4").string();
  try {
    VideoFile bad(nowhere, 10.0, cv::Size(64, 48));
    FAIL() << "opened a file in a folder that does not exist";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(nowhere), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace murk
