#include "harness/video_file.h"

extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/opt.h>
#include <libswscale/swscale.h>
}

#include <stdexcept>

namespace murk {
namespace {

std::string AvError(int code) {
  char text[AV_ERROR_MAX_STRING_SIZE] = {};
  av_strerror(code, text, sizeof text);
  return text;
}

}  // namespace

VideoFile::VideoFile(const std::string& path, double fps, cv::Size size)
    : path_(path), size_(size) {
  auto fail = [&](const std::string& what) {
    Close();
    throw std::runtime_error(path_ + ": cannot write the video: " + what);
  };
  av_log_set_level(AV_LOG_ERROR);  // not x264's statistics on every close
  const int width = size.width & ~1, height = size.height & ~1;
  if (width < 2 || height < 2 || !(fps > 0.0)) fail("no frame size or rate");
  if (avformat_alloc_output_context2(&format_, nullptr, "mp4", path.c_str()) < 0 || !format_)
    fail("FFmpeg has no MP4 muxer");
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) codec = avcodec_find_encoder(AV_CODEC_ID_MPEG4);
  if (!codec) fail("FFmpeg has neither libx264 nor an MPEG-4 encoder");
  codec_ = codec->name;
  stream_ = avformat_new_stream(format_, nullptr);
  encoder_ = avcodec_alloc_context3(codec);
  frame_ = av_frame_alloc();
  packet_ = av_packet_alloc();
  if (!stream_ || !encoder_ || !frame_ || !packet_) fail("out of memory");
  encoder_->width = width;
  encoder_->height = height;
  encoder_->framerate = av_d2q(fps, 1000);
  encoder_->time_base = av_inv_q(encoder_->framerate);
  encoder_->pix_fmt = AV_PIX_FMT_YUV420P;
  encoder_->gop_size = static_cast<int>(fps * 10.0 + 0.5);  // a key frame every 10 s, for seeking
  encoder_->thread_count = 1;
  if (format_->oformat->flags & AVFMT_GLOBALHEADER) encoder_->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  if (codec_ == "libx264") {
    av_opt_set(encoder_->priv_data, "preset", "veryfast", 0);
    av_opt_set_int(encoder_->priv_data, "crf", kQuality, 0);
  } else {
    encoder_->bit_rate = 4'000'000;
  }
  int rc = avcodec_open2(encoder_, codec, nullptr);
  if (rc < 0) fail("opening " + codec_ + ": " + AvError(rc));
  if ((rc = avcodec_parameters_from_context(stream_->codecpar, encoder_)) < 0) fail(AvError(rc));
  stream_->time_base = encoder_->time_base;
  if ((rc = avio_open(&format_->pb, path.c_str(), AVIO_FLAG_WRITE)) < 0) fail(AvError(rc));
  AVDictionary* options = nullptr;
  av_dict_set(&options, "movflags", "faststart", 0);
  rc = avformat_write_header(format_, &options);
  av_dict_free(&options);
  if (rc < 0) fail(AvError(rc));
  frame_->format = encoder_->pix_fmt;
  frame_->width = width;
  frame_->height = height;
  if ((rc = av_frame_get_buffer(frame_, 0)) < 0) fail(AvError(rc));
  scaler_ = sws_getContext(size.width, size.height, AV_PIX_FMT_BGR24, width, height, AV_PIX_FMT_YUV420P,
                           SWS_BILINEAR, nullptr, nullptr, nullptr);
  if (!scaler_) fail("no BGR to YUV 4:2:0 converter");
  open_ = true;
}

VideoFile::~VideoFile() {
  try {
    Close();
  } catch (const std::exception&) {
    // A destructor does not throw; Close() reports to callers that ask.
  }
}

void VideoFile::Write(const cv::Mat& bgr) {
  if (!open_) throw std::runtime_error(path_ + ": the video is closed");
  if (bgr.type() != CV_8UC3 || bgr.size() != size_)
    throw std::runtime_error(path_ + ": a video frame must be 8-bit BGR of the size it was opened with");
  int rc = av_frame_make_writable(frame_);
  if (rc < 0) throw std::runtime_error(path_ + ": " + AvError(rc));
  const std::uint8_t* source[] = {bgr.data};
  const int stride[] = {static_cast<int>(bgr.step[0])};
  sws_scale(scaler_, source, stride, 0, bgr.rows, frame_->data, frame_->linesize);
  frame_->pts = next_pts_++;
  if ((rc = avcodec_send_frame(encoder_, frame_)) < 0) throw std::runtime_error(path_ + ": " + AvError(rc));
  Drain();
}

void VideoFile::Drain() {
  for (;;) {
    const int rc = avcodec_receive_packet(encoder_, packet_);
    if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
    if (rc < 0) throw std::runtime_error(path_ + ": encoding: " + AvError(rc));
    if (packet_->duration == 0) packet_->duration = 1;  // one frame, so the last one counts in the file's length
    av_packet_rescale_ts(packet_, encoder_->time_base, stream_->time_base);
    packet_->stream_index = stream_->index;
    const int written = av_interleaved_write_frame(format_, packet_);  // takes the packet's data
    if (written < 0) throw std::runtime_error(path_ + ": writing: " + AvError(written));
  }
}

void VideoFile::Close() {
  const bool was_open = open_;
  open_ = false;
  std::string error;
  if (was_open) {
    try {
      if (avcodec_send_frame(encoder_, nullptr) >= 0) Drain();
    } catch (const std::exception& e) {
      error = e.what();
    }
    const int rc = av_write_trailer(format_);
    if (rc < 0 && error.empty()) error = path_ + ": writing the index: " + AvError(rc);
  }
  if (format_ && format_->pb) avio_closep(&format_->pb);
  sws_freeContext(scaler_);
  scaler_ = nullptr;
  av_packet_free(&packet_);
  av_frame_free(&frame_);
  avcodec_free_context(&encoder_);
  avformat_free_context(format_);
  format_ = nullptr;
  stream_ = nullptr;
  if (!error.empty()) throw std::runtime_error(error);
}

}  // namespace murk
