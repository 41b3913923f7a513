#include "fbd/io/ffmpeg_util.h"

#include <cstdio>
#include <mutex>

#include "fbd/core/error.h"
#include "fbd/core/log.h"

namespace fbd::io::ff {

std::string error_string(int av_error) {
  char buf[AV_ERROR_MAX_STRING_SIZE] = {0};
  av_strerror(av_error, buf, sizeof buf);
  return buf;
}

void check(int rc, const std::string& file, const std::string& what) {
  if (rc < 0) throw_input_error(file, what + ": " + error_string(rc));
}

FramePtr make_frame() {
  AVFrame* f = av_frame_alloc();
  if (!f) throw_internal_error("FFmpeg", "out of memory allocating a frame");
  return FramePtr(f);
}

PacketPtr make_packet() {
  AVPacket* p = av_packet_alloc();
  if (!p) throw_internal_error("FFmpeg", "out of memory allocating a packet");
  return PacketPtr(p);
}

namespace {
void log_callback(void* avcl, int level, const char* fmt, va_list args) {
  if (level > AV_LOG_WARNING) return;
  // FFmpeg's decoder chatter about damaged streams is useful at debug level only:
  // the reader reports the outcome itself in one clear error or warning.
  if (!fbd::log::enabled(fbd::log::Level::kDebug)) return;
  char line[1024];
  int prefix = 1;
  av_log_format_line(avcl, level, fmt, args, line, sizeof line, &prefix);
  std::string text(line);
  while (!text.empty() && (text.back() == '\n' || text.back() == '\r')) text.pop_back();
  if (!text.empty()) fbd::log::debug("ffmpeg: ", text);
}
}  // namespace

void limit_allocations() {
  static std::once_flag once;
  std::call_once(once, [] { av_max_alloc(kMaxAllocationBytes); });
}

void install_log_callback() {
  static std::once_flag once;
  std::call_once(once, [] { av_log_set_callback(log_callback); });
}

}  // namespace fbd::io::ff
