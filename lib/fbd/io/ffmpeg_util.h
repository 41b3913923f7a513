#pragma once
// Private helpers shared by the FFmpeg reader and writer. Not part of the
// public io API: include only from io/*.cc.
extern "C" {
#include <libavcodec/avcodec.h>
#include <libavformat/avformat.h>
#include <libavutil/avutil.h>
#include <libswresample/swresample.h>
#include <libswscale/swscale.h>
}

#include <memory>
#include <string>

#include "fbd/core/time_base.h"

namespace fbd::io::ff {

std::string error_string(int av_error);
// Throws fbd::Error (input) "<file>: <what>: <av error>" when rc < 0.
void check(int rc, const std::string& file, const std::string& what);

inline Rational to_rational(AVRational r) { return Rational{r.num, r.den}; }
inline AVRational to_av(Rational r) { return AVRational{static_cast<int>(r.num), static_cast<int>(r.den)}; }

struct CodecContextDeleter {
  void operator()(AVCodecContext* c) const { avcodec_free_context(&c); }
};
struct FrameDeleter {
  void operator()(AVFrame* f) const { av_frame_free(&f); }
};
struct PacketDeleter {
  void operator()(AVPacket* p) const { av_packet_free(&p); }
};
struct SwrDeleter {
  void operator()(SwrContext* s) const { swr_free(&s); }
};
struct SwsDeleter {
  void operator()(SwsContext* s) const { sws_freeContext(s); }
};
using CodecContextPtr = std::unique_ptr<AVCodecContext, CodecContextDeleter>;
using FramePtr = std::unique_ptr<AVFrame, FrameDeleter>;
using PacketPtr = std::unique_ptr<AVPacket, PacketDeleter>;
using SwrPtr = std::unique_ptr<SwrContext, SwrDeleter>;
using SwsPtr = std::unique_ptr<SwsContext, SwsDeleter>;

FramePtr make_frame();
PacketPtr make_packet();
// Routes FFmpeg's own log lines through our logger (warnings and worse only).
void install_log_callback();

// The most FFmpeg may allocate at once (av_max_alloc). A damaged MP4 can
// declare a table of 150 million entries in 24 bytes (found by fuzz_media: a
// ctts box), and the demuxer allocates it before reading one; no clip's
// index or frame needs this much.
inline constexpr size_t kMaxAllocationBytes = size_t{512} << 20;
void limit_allocations();

}  // namespace fbd::io::ff
