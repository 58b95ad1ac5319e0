// A run's video.mp4: H.264 in MP4 through FFmpeg's libraries (Debian's
// libavformat, libavcodec with libx264, libswscale), MPEG-4 part 2 where
// libx264 is missing.
//
// OpenCV 4.6's VideoWriter opens libx264 at its default preset ("medium")
// and constant-rate factor 23, which it gives no way to change: on a
// shop_fog flight that encoder was 11 % of the process's CPU.  Here the
// preset and the quality are chosen: x264's "veryfast" (about 4× cheaper
// than "medium") at constant-rate factor kQuality, one encoder thread (the
// video has a lane of its own and must not take the cameras' cores), and
// the index at the front of the file ("faststart") so a browser plays it
// while it loads.
#pragma once

#include <opencv2/core.hpp>
#include <string>

struct AVFormatContext;
struct AVCodecContext;
struct AVStream;
struct AVFrame;
struct AVPacket;
struct SwsContext;

namespace murk {

class VideoFile {
 public:
  static constexpr int kQuality = 28;  // x264's constant-rate factor: 0 lossless, 51 worst

  /// Opens `path` for frames of `size` (BGR, 8-bit) at `fps`; the video is
  /// that size rounded down to even (what 4:2:0 chroma needs).  Throws
  /// std::runtime_error naming the path if it cannot.
  VideoFile(const std::string& path, double fps, cv::Size size);
  ~VideoFile();  // closes, as Close()
  VideoFile(const VideoFile&) = delete;
  VideoFile& operator=(const VideoFile&) = delete;

  /// Appends a frame (CV_8UC3, BGR, the size given at opening).
  void Write(const cv::Mat& bgr);
  /// Flushes the encoder and writes the file's index; later writes throw.
  void Close();
  /// "libx264" or the fallback's name.
  const std::string& codec() const { return codec_; }

 private:
  /// Writes the packets the encoder has ready.
  void Drain();

  std::string path_;
  std::string codec_;
  cv::Size size_;
  AVFormatContext* format_{nullptr};
  AVCodecContext* encoder_{nullptr};
  AVStream* stream_{nullptr};
  AVFrame* frame_{nullptr};
  AVPacket* packet_{nullptr};
  SwsContext* scaler_{nullptr};
  long long next_pts_{0};
  bool open_{false};
};

}  // namespace murk
