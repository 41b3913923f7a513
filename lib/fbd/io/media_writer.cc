#include "fbd/io/media_writer.h"

extern "C" {
#include <libavutil/display.h>
#include <libavutil/opt.h>
}

#include <algorithm>
#include <cmath>
#include <cstring>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/threads.h"
#include "fbd/io/ffmpeg_util.h"

namespace fbd::io {
namespace fs = std::filesystem;

AudioCodec parse_audio_codec(const std::string& name) {
  if (name == "aac") return AudioCodec::kAac;
  if (name == "pcm") return AudioCodec::kPcm;
  if (name == "alac") return AudioCodec::kAlac;
  if (name == "none") return AudioCodec::kNone;
  throw_input_error(name, "unknown audio codec (valid: aac, pcm, alac, none)", "audio_codec");
}

std::string to_string(AudioCodec codec) {
  switch (codec) {
    case AudioCodec::kAac: return "aac";
    case AudioCodec::kPcm: return "pcm";
    case AudioCodec::kAlac: return "alac";
    case AudioCodec::kNone: return "none";
  }
  return "none";
}

namespace {
// Video ticks: fine enough for any phone rate and exact for 240/120/60/30 fps.
constexpr AVRational kVideoTimeBase{1, 96000};
}  // namespace

struct MediaWriter::State {
  std::string name;
  MediaWriterConfig config;
  std::unique_ptr<AtomicFile> file;
  AVFormatContext* fmt = nullptr;
  AVStream* vstream = nullptr;
  AVStream* astream = nullptr;
  ff::CodecContextPtr venc, aenc;
  ff::SwsPtr sws;
  ff::FramePtr vframe, aframe;
  std::vector<float> audio_fifo;
  int64_t audio_samples_sent = 0;
  int64_t frames = 0;
  int64_t last_pts = AV_NOPTS_VALUE;
  bool header_written = false;
  bool finished = false;

  ~State() {
    if (fmt) {
      if (fmt->pb) avio_closep(&fmt->pb);
      avformat_free_context(fmt);
    }
  }

  void open(const fs::path& path);
  void add_video();
  void add_audio();
  void encode(AVCodecContext* enc, AVStream* st, AVFrame* frame);
  void send_audio(bool flush);
};

void MediaWriter::State::open(const fs::path& path) {
  name = path.string();
  if (config.width <= 0 || config.height <= 0 || config.width % 2 || config.height % 2)
    throw_input_error(name, "frame size must be positive and even, got " +
                                std::to_string(config.width) + "x" + std::to_string(config.height));
  if (config.frame_rate.num <= 0 || config.frame_rate.den <= 0)
    throw_input_error(name, "frame rate must be positive", "frame_rate");
  ff::install_log_callback();
  file = std::make_unique<AtomicFile>(path);
  const std::string ext = path.extension().string();
  const char* muxer = ext == ".mp4" ? "mp4" : ext == ".mov" ? "mov" : ext == ".mkv" ? "matroska" : nullptr;
  if (!muxer) throw_input_error(name, "unsupported container '" + ext + "' (use .mov, .mp4 or .mkv)");
  if (config.audio_codec == AudioCodec::kPcm && ext == ".mp4")
    throw_input_error(name, "PCM audio cannot be stored in MP4 by this FFmpeg; use .mov, or the "
                            "lossless alac codec in MP4");
  ff::check(avformat_alloc_output_context2(&fmt, nullptr, muxer, file->temp_path().c_str()), name,
            "cannot create container");
  add_video();
  if (config.audio_codec != AudioCodec::kNone) add_audio();
  for (const auto& [k, v] : config.metadata) av_dict_set(&fmt->metadata, k.c_str(), v.c_str(), 0);
  ff::check(avio_open(&fmt->pb, file->temp_path().c_str(), AVIO_FLAG_WRITE), name, "cannot write");
  AVDictionary* opts = nullptr;
  // Reverse-DNS keys (e.g. com.android.capture.fps) need the mdta tag style.
  const bool custom_keys = std::any_of(config.metadata.begin(), config.metadata.end(),
                                       [](const auto& kv) { return kv.first.find('.') != std::string::npos; });
  if (custom_keys && std::string(muxer) != "matroska") av_dict_set(&opts, "movflags", "use_metadata_tags", 0);
  const int rc = avformat_write_header(fmt, &opts);
  av_dict_free(&opts);
  ff::check(rc, name, "cannot write header");
  header_written = true;
}

void MediaWriter::State::add_video() {
  const AVCodec* codec = avcodec_find_encoder_by_name("libx264");
  if (!codec) throw_internal_error("FFmpeg", "libx264 encoder not available");
  venc.reset(avcodec_alloc_context3(codec));
  AVCodecContext* c = venc.get();
  c->width = config.width;
  c->height = config.height;
  c->pix_fmt = AV_PIX_FMT_YUV420P;
  c->time_base = kVideoTimeBase;
  c->framerate = ff::to_av(config.frame_rate);
  c->gop_size = config.gop_frames > 0 ? config.gop_frames
                                      : static_cast<int>(std::lround(config.frame_rate.to_double()));
  c->thread_count = config.encoder_threads > 0 ? config.encoder_threads : num_threads();
  if (config.bitrate_bps > 0) {
    c->bit_rate = config.bitrate_bps;
    c->rc_max_rate = config.bitrate_bps;
    c->rc_buffer_size = static_cast<int>(config.bitrate_bps);
  }
  if (fmt->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  AVDictionary* opts = nullptr;
  av_dict_set(&opts, "preset", config.preset.c_str(), 0);
  if (config.bitrate_bps <= 0) av_dict_set(&opts, "crf", std::to_string(config.crf).c_str(), 0);
  const int rc = avcodec_open2(c, codec, &opts);
  av_dict_free(&opts);
  ff::check(rc, name, "cannot open H.264 encoder");
  vstream = avformat_new_stream(fmt, nullptr);
  vstream->time_base = c->time_base;
  vstream->avg_frame_rate = c->framerate;
  ff::check(avcodec_parameters_from_context(vstream->codecpar, c), name, "video stream setup");
  if (config.rotation_deg % 360 != 0) {
    auto* matrix = reinterpret_cast<int32_t*>(
        av_stream_new_side_data(vstream, AV_PKT_DATA_DISPLAYMATRIX, 9 * sizeof(int32_t)));
    if (!matrix) throw_internal_error("FFmpeg", "out of memory");
    av_display_rotation_set(matrix, -static_cast<double>(config.rotation_deg));
  }
  vframe = ff::make_frame();
  vframe->format = c->pix_fmt;
  vframe->width = c->width;
  vframe->height = c->height;
  ff::check(av_frame_get_buffer(vframe.get(), 0), name, "frame buffer");
  sws.reset(sws_getContext(c->width, c->height, AV_PIX_FMT_BGR24, c->width, c->height,
                           AV_PIX_FMT_YUV420P, SWS_BICUBIC, nullptr, nullptr, nullptr));
}

void MediaWriter::State::add_audio() {
  const char* codec_name = config.audio_codec == AudioCodec::kAac    ? "aac"
                           : config.audio_codec == AudioCodec::kAlac ? "alac"
                                                                     : "pcm_s16le";
  const AVCodec* codec = avcodec_find_encoder_by_name(codec_name);
  if (!codec) throw_internal_error("FFmpeg", std::string(codec_name) + " encoder not available");
  aenc.reset(avcodec_alloc_context3(codec));
  AVCodecContext* c = aenc.get();
  c->sample_rate = config.sample_rate_hz;
  av_channel_layout_default(&c->ch_layout, 1);
  c->time_base = AVRational{1, config.sample_rate_hz};
  c->bit_rate = config.audio_codec == AudioCodec::kAac ? config.audio_bitrate_bps : 0;
  // Pick the encoder's first sample format; the conversion below handles all we may get.
  c->sample_fmt = codec->sample_fmts ? codec->sample_fmts[0] : AV_SAMPLE_FMT_S16;
  if (fmt->oformat->flags & AVFMT_GLOBALHEADER) c->flags |= AV_CODEC_FLAG_GLOBAL_HEADER;
  ff::check(avcodec_open2(c, codec, nullptr), name, std::string("cannot open ") + codec_name + " encoder");
  astream = avformat_new_stream(fmt, nullptr);
  astream->time_base = c->time_base;
  ff::check(avcodec_parameters_from_context(astream->codecpar, c), name, "audio stream setup");
  aframe = ff::make_frame();
}

void MediaWriter::State::encode(AVCodecContext* enc, AVStream* st, AVFrame* frame) {
  int rc = avcodec_send_frame(enc, frame);
  if (rc < 0) throw_internal_error(name, "encoding failed: " + ff::error_string(rc));
  auto pkt = ff::make_packet();
  while ((rc = avcodec_receive_packet(enc, pkt.get())) >= 0) {
    av_packet_rescale_ts(pkt.get(), enc->time_base, st->time_base);
    pkt->stream_index = st->index;
    rc = av_interleaved_write_frame(fmt, pkt.get());
    if (rc < 0) throw_internal_error(name, "writing failed: " + ff::error_string(rc));
  }
  if (rc != AVERROR(EAGAIN) && rc != AVERROR_EOF)
    throw_internal_error(name, "encoding failed: " + ff::error_string(rc));
}

void MediaWriter::State::send_audio(bool flush) {
  AVCodecContext* c = aenc.get();
  const int frame_size = c->frame_size > 0 ? c->frame_size : 1024;
  while (audio_fifo.size() >= static_cast<size_t>(frame_size) || (flush && !audio_fifo.empty())) {
    int n = std::min<int>(frame_size, static_cast<int>(audio_fifo.size()));
    const bool small_ok = c->frame_size <= 0 ||
                          (c->codec->capabilities & AV_CODEC_CAP_SMALL_LAST_FRAME) ||
                          (c->codec->capabilities & AV_CODEC_CAP_VARIABLE_FRAME_SIZE);
    if (n < frame_size && !small_ok) {
      audio_fifo.resize(frame_size, 0.0f);  // pad the last frame with silence
      n = frame_size;
    }
    av_frame_unref(aframe.get());
    aframe->format = c->sample_fmt;
    aframe->nb_samples = n;
    aframe->sample_rate = c->sample_rate;
    av_channel_layout_copy(&aframe->ch_layout, &c->ch_layout);
    ff::check(av_frame_get_buffer(aframe.get(), 0), name, "audio buffer");
    uint8_t* dst = aframe->data[0];
    for (int i = 0; i < n; ++i) {
      const float s = std::clamp(audio_fifo[static_cast<size_t>(i)], -1.0f, 1.0f);
      switch (c->sample_fmt) {
        case AV_SAMPLE_FMT_FLT:
        case AV_SAMPLE_FMT_FLTP: reinterpret_cast<float*>(dst)[i] = s; break;
        case AV_SAMPLE_FMT_S16:
        case AV_SAMPLE_FMT_S16P:
          reinterpret_cast<int16_t*>(dst)[i] = static_cast<int16_t>(std::lround(s * 32767.0f));
          break;
        case AV_SAMPLE_FMT_S32:
        case AV_SAMPLE_FMT_S32P:
          reinterpret_cast<int32_t*>(dst)[i] = static_cast<int32_t>(std::lround(s * 2147483520.0));
          break;
        default: throw_internal_error(name, "unsupported audio sample format");
      }
    }
    aframe->pts = audio_samples_sent;
    audio_samples_sent += n;
    audio_fifo.erase(audio_fifo.begin(), audio_fifo.begin() + std::min<size_t>(n, audio_fifo.size()));
    encode(c, astream, aframe.get());
  }
}

MediaWriter::MediaWriter(const fs::path& path, const MediaWriterConfig& config)
    : state_(std::make_unique<State>()) {
  state_->config = config;
  state_->open(path);
}

MediaWriter::~MediaWriter() = default;

int64_t MediaWriter::frames_written() const { return state_->frames; }

void MediaWriter::write_frame(const cv::Mat& bgr) {
  write_frame(bgr, frame_time_s(state_->frames, state_->config.frame_rate));
}

void MediaWriter::write_frame(const cv::Mat& bgr, double t_s) {
  State& s = *state_;
  if (s.finished) throw_internal_error(s.name, "write after finish");
  if (bgr.type() != CV_8UC3 || bgr.cols != s.config.width || bgr.rows != s.config.height)
    throw_internal_error(s.name, "frame must be " + std::to_string(s.config.width) + "x" +
                                     std::to_string(s.config.height) + " BGR");
  const int64_t pts = seconds_to_pts(t_s, ff::to_rational(kVideoTimeBase));
  if (s.last_pts != AV_NOPTS_VALUE && pts <= s.last_pts)
    throw_internal_error(s.name, "frame times must increase");
  s.last_pts = pts;
  ff::check(av_frame_make_writable(s.vframe.get()), s.name, "frame buffer");
  const cv::Mat cont = bgr.isContinuous() ? bgr : bgr.clone();
  const uint8_t* src[1] = {cont.data};
  const int src_stride[1] = {static_cast<int>(cont.step[0])};
  sws_scale(s.sws.get(), src, src_stride, 0, cont.rows, s.vframe->data, s.vframe->linesize);
  s.vframe->pts = pts;
  s.encode(s.venc.get(), s.vstream, s.vframe.get());
  ++s.frames;
}

void MediaWriter::write_audio(const float* samples, size_t count) {
  State& s = *state_;
  if (!s.aenc) throw_internal_error(s.name, "writer was configured without audio");
  s.audio_fifo.insert(s.audio_fifo.end(), samples, samples + count);
  s.send_audio(false);
}

void MediaWriter::finish() {
  State& s = *state_;
  if (s.finished) return;
  if (s.aenc) {
    s.send_audio(true);
    s.encode(s.aenc.get(), s.astream, nullptr);
  }
  s.encode(s.venc.get(), s.vstream, nullptr);
  ff::check(av_write_trailer(s.fmt), s.name, "cannot finish file");
  avio_closep(&s.fmt->pb);
  s.file->commit();
  s.finished = true;
}

}  // namespace fbd::io
