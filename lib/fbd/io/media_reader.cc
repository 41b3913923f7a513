#include "fbd/io/media_reader.h"

extern "C" {
#include <libavutil/display.h>
#include <libavutil/opt.h>
}

#include <algorithm>
#include <cmath>
#include <opencv2/core.hpp>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/strprintf.h"
#include "fbd/core/threads.h"
#include "fbd/io/ffmpeg_util.h"
#include "fbd/io/frame_blocks.h"

namespace fbd::io {
namespace fs = std::filesystem;

namespace {

int clockwise_rotation(const AVStream* st) {
  size_t size = 0;
  const uint8_t* data = av_stream_get_side_data(st, AV_PKT_DATA_DISPLAYMATRIX, &size);
  if (!data || size < 9 * sizeof(int32_t)) return 0;
  const double ccw = av_display_rotation_get(reinterpret_cast<const int32_t*>(data));
  if (std::isnan(ccw)) return 0;
  int cw = static_cast<int>(std::lround(-ccw)) % 360;
  if (cw < 0) cw += 360;
  return (cw + 45) / 90 * 90 % 360;  // snap to quarter turns, as players do
}

constexpr double kMaxCaptureFps = 100000;

double stream_seconds(int64_t value, AVRational tb) {
  return value == AV_NOPTS_VALUE ? 0.0 : pts_to_seconds(value, ff::to_rational(tb));
}

// FFmpeg passes on a negative duration from damaged sample tables (found by
// fuzz_media: -1e13 s from an stts entry); such a duration is unknown, 0.
double duration_seconds(int64_t value, AVRational tb) {
  const double d = stream_seconds(value, tb);
  return std::isfinite(d) && d > 0 ? d : 0.0;
}

}  // namespace

struct MediaReader::State {
  fs::path path;
  std::string name;
  MediaReaderOptions options;
  AVFormatContext* fmt = nullptr;
  int video_index = -1;
  int audio_index = -1;
  MediaInfo info;
  ff::SwsPtr sws;
  int sws_w = 0, sws_h = 0, sws_fmt = -1;
  FrameBlocks blocks;

  ~State() {
    if (fmt) avformat_close_input(&fmt);
  }

  ff::CodecContextPtr open_decoder(int index) const {
    const AVStream* st = fmt->streams[index];
    const AVCodec* codec = avcodec_find_decoder(st->codecpar->codec_id);
    if (!codec)
      throw_input_error(
          name, "no decoder for codec " + std::string(avcodec_get_name(st->codecpar->codec_id)));
    ff::CodecContextPtr ctx(avcodec_alloc_context3(codec));
    ff::check(avcodec_parameters_to_context(ctx.get(), st->codecpar), name, "decoder setup");
    ctx->pkt_timebase = st->time_base;
    if (st->codecpar->codec_type == AVMEDIA_TYPE_VIDEO)
      ctx->thread_count = options.decoder_threads > 0 ? options.decoder_threads : num_threads();
    ff::check(avcodec_open2(ctx.get(), codec, nullptr), name, "cannot open decoder");
    return ctx;
  }

  // Seeks the demuxer so that decoding from here reaches file time t_file_s.
  void seek(int index, double t_file_s) {
    const AVStream* st = fmt->streams[index];
    if (!std::isfinite(t_file_s)) t_file_s = -1e9;
    int64_t target = seconds_to_pts(std::max(t_file_s, -1e6), ff::to_rational(st->time_base));
    if (st->start_time != AV_NOPTS_VALUE) target = std::max(target, st->start_time);
    if (av_seek_frame(fmt, index, target, AVSEEK_FLAG_BACKWARD) < 0) {
      // Some files cannot seek; reading from the start is slower but correct.
      ff::check(avformat_seek_file(fmt, -1, INT64_MIN, 0, INT64_MAX, 0), name, "cannot rewind");
    }
  }

  // `t_s`: the frame's time, for the message when its size is not the stream's.
  // `blocks`: where a kept frame's memory comes from; null: the heap.
  cv::Mat to_bgr(const AVFrame* frame, double t_s, FrameBlocks* blocks) {
    // Every frame of a clip must share one size (the masks, the flow and the
    // camera model all assume it); a stream whose size changes part-way (a
    // spliced or damaged file) is refused rather than scaled.
    if (info.video &&
        (frame->width != info.video->coded_width || frame->height != info.video->coded_height))
      throw_input_error(name, "the frame at " + strprintf("%.3f", t_s) + " s decodes at " +
                                  std::to_string(frame->width) + "x" +
                                  std::to_string(frame->height) + ", but the stream is " +
                                  std::to_string(info.video->coded_width) + "x" +
                                  std::to_string(info.video->coded_height) +
                                  " (a stream whose frame size changes is not supported)");
    if (!sws || frame->width != sws_w || frame->height != sws_h || frame->format != sws_fmt) {
      sws.reset(sws_getContext(
          frame->width, frame->height, static_cast<AVPixelFormat>(frame->format), frame->width,
          frame->height, AV_PIX_FMT_BGR24, SWS_BILINEAR, nullptr, nullptr, nullptr));
      if (!sws) throw_input_error(name, "cannot convert pixel format");
      sws_w = frame->width, sws_h = frame->height, sws_fmt = frame->format;
    }
    const int rot = options.apply_rotation && info.video ? info.video->rotation_deg : 0;
    const bool turned = rot == 90 || rot == 180 || rot == 270;
    cv::Mat bgr = blocks && !turned ? blocks->take(frame->height, frame->width, CV_8UC3)
                                    : cv::Mat(frame->height, frame->width, CV_8UC3);
    uint8_t* dst[1] = {bgr.data};
    int dst_stride[1] = {static_cast<int>(bgr.step[0])};
    sws_scale(sws.get(), frame->data, frame->linesize, 0, frame->height, dst, dst_stride);
    if (!turned) return bgr;
    const bool sideways = rot != 180;
    cv::Mat out;
    if (blocks)
      out = blocks->take(sideways ? frame->width : frame->height,
                         sideways ? frame->height : frame->width, CV_8UC3);
    cv::rotate(bgr, out,
               rot == 90    ? cv::ROTATE_90_CLOCKWISE
               : rot == 180 ? cv::ROTATE_180
                            : cv::ROTATE_90_COUNTERCLOCKWISE);
    return out;
  }

  void probe();
  void detect_time_mapping();
};

void MediaReader::State::probe() {
  name = path.string();
  if (!fs::exists(path)) throw_input_error(name, "no such file");
  if (fs::is_directory(path)) throw_input_error(name, "is a folder, not a media file");
  if (fs::file_size(path) == 0) throw_input_error(name, "file is empty");
  ff::install_log_callback();
  ff::limit_allocations();
  int rc = avformat_open_input(&fmt, path.c_str(), nullptr, nullptr);
  if (rc == AVERROR(ENOMEM)) {
    fmt = nullptr;
    throw_input_error(name, "damaged header: it asks for more than " +
                                std::to_string(ff::kMaxAllocationBytes >> 20) +
                                " MB at once (a sample table larger than the file?)");
  }
  if (rc < 0) {
    fmt = nullptr;
    throw_input_error(name,
                      "not a readable media file (truncated or corrupt?): " + ff::error_string(rc));
  }
  rc = avformat_find_stream_info(fmt, nullptr);
  if (rc < 0) throw_input_error(name, "cannot read stream information: " + ff::error_string(rc));

  info.path = path;
  info.container = fmt->iformat ? fmt->iformat->name : "";
  for (const AVDictionaryEntry* e = nullptr;
       (e = av_dict_get(fmt->metadata, "", e, AV_DICT_IGNORE_SUFFIX));)
    info.metadata[e->key] = e->value;
  video_index = av_find_best_stream(fmt, AVMEDIA_TYPE_VIDEO, -1, -1, nullptr, 0);
  audio_index = av_find_best_stream(fmt, AVMEDIA_TYPE_AUDIO, -1, video_index, nullptr, 0);
  if (video_index < 0) throw_input_error(name, "has no video stream");

  const AVStream* vs = fmt->streams[video_index];
  for (const AVDictionaryEntry* e = nullptr;
       (e = av_dict_get(vs->metadata, "", e, AV_DICT_IGNORE_SUFFIX));)
    info.metadata.emplace(e->key, e->value);
  if (vs->codecpar->width <= 0 || vs->codecpar->height <= 0)
    throw_input_error(name, "video stream has no frame size (damaged header?)");
  VideoStreamInfo v;
  v.coded_width = vs->codecpar->width;
  v.coded_height = vs->codecpar->height;
  v.rotation_deg = options.apply_rotation ? clockwise_rotation(vs) : 0;
  const bool swap = v.rotation_deg == 90 || v.rotation_deg == 270;
  v.width = swap ? v.coded_height : v.coded_width;
  v.height = swap ? v.coded_width : v.coded_height;
  v.time_base = ff::to_rational(vs->time_base);
  v.nominal_frame_rate =
      ff::to_rational(vs->avg_frame_rate.num > 0 ? vs->avg_frame_rate : vs->r_frame_rate);
  // A media time scale of 0, which FFmpeg replaces by 1, puts frames
  // hundreds of seconds apart: nothing here can time such a clip.
  if (v.nominal_frame_rate.num > 0 && v.nominal_frame_rate.to_double() < 1.0)
    throw_input_error(name, "damaged header: a video frame rate of " +
                                std::to_string(v.nominal_frame_rate.to_double()) +
                                " fps (below 1 fps; a media time scale of 0?)");
  v.codec = avcodec_get_name(vs->codecpar->codec_id);
  v.frame_count = vs->nb_frames;
  v.start_time_s = stream_seconds(vs->start_time, vs->time_base);
  v.duration_s = duration_seconds(vs->duration, vs->time_base);
  info.video = v;

  if (audio_index >= 0) {
    const AVStream* as = fmt->streams[audio_index];
    AudioStreamInfo a;
    a.sample_rate_hz = as->codecpar->sample_rate;
    a.channels = as->codecpar->ch_layout.nb_channels;
    a.codec = avcodec_get_name(as->codecpar->codec_id);
    a.start_time_s = stream_seconds(as->start_time, as->time_base);
    a.duration_s = duration_seconds(as->duration, as->time_base);
    if (a.sample_rate_hz <= 0 || a.channels <= 0) {
      log::warn(name, ": audio stream has no sample rate or channels; ignoring it");
      audio_index = -1;
    } else {
      info.audio = a;
    }
  }
  info.duration_s = fmt->duration != AV_NOPTS_VALUE && fmt->duration > 0
                        ? fmt->duration / double(AV_TIME_BASE)
                        : v.duration_s;
  detect_time_mapping();
}

void MediaReader::State::detect_time_mapping() {
  TimeMapping& m = info.time_mapping;
  std::string capture = info.metadata.count("com.android.capture.fps")
                            ? info.metadata.at("com.android.capture.fps")
                            : "";
  const double nominal =
      info.video->nominal_frame_rate.valid() && info.video->nominal_frame_rate.num > 0
          ? info.video->nominal_frame_rate.to_double()
          : 0.0;
  if (!capture.empty()) {
    try {
      m.capture_fps = std::stod(capture);
    } catch (const std::exception&) {
      log::warn(name, ": ignoring unreadable com.android.capture.fps tag '", capture, "'");
    }
    // "nan", "inf" or 1e300 would scale every time to NaN or zero; phones
    // capture at most a few thousand frames a second.
    if (!std::isfinite(m.capture_fps) || m.capture_fps < 0 || m.capture_fps > kMaxCaptureFps) {
      log::warn(name, ": ignoring com.android.capture.fps tag '", capture, "': not a frame rate");
      m.capture_fps = 0;
    }
  }
  if (!options.map_capture_rate || m.capture_fps <= 0 || nominal <= 0 ||
      m.capture_fps < nominal * 1.2) {
    m.description = m.capture_fps > 0
                        ? "real time (capture-rate tag " + capture + " matches the timeline)"
                        : "real time (container timestamps)";
    return;
  }
  // Playback timeline slowed by capture/nominal: real time = file time · nominal/capture.
  m.video_scale = nominal / m.capture_fps;
  m.description = "slow motion: capture " + capture + " fps played at " + std::to_string(nominal) +
                  " fps, video times scaled by " + std::to_string(m.video_scale);
  if (info.audio) {
    const double vd = info.video->duration_s, ad = info.audio->duration_s;
    // Audio stretched with the video keeps the file's duration; audio kept in
    // real time lasts only the real duration.
    if (vd > 0 && ad > 0 && std::abs(ad - vd) < 0.25 * vd) {
      m.audio_scale = m.video_scale;
      m.description += ", audio stretched with the video and mapped the same way";
    } else {
      m.description += ", audio already in real time";
    }
  }
  info.video->start_time_s *= m.video_scale;
  info.video->duration_s *= m.video_scale;
  if (info.audio) {
    info.audio->start_time_s *= m.audio_scale;
    info.audio->duration_s *= m.audio_scale;
  }
  info.duration_s = std::max(info.video->duration_s, info.audio ? info.audio->duration_s : 0.0);
}

MediaReader::MediaReader(const fs::path& path, MediaReaderOptions options)
    : state_(std::make_unique<State>()) {
  state_->path = path;
  state_->options = options;
  state_->probe();
  const TimeMapping& m = state_->info.time_mapping;
  if (m.capture_fps > 0 || m.video_scale != 1.0)
    log::info(path.string(), ": time mapping: ", m.description);
  else
    log::debug(path.string(), ": time mapping: ", m.description);
}

MediaReader::~MediaReader() = default;

const MediaInfo& MediaReader::info() const {
  return state_->info;
}

std::vector<double> MediaReader::frame_times_s() {
  State& s = *state_;
  s.seek(s.video_index, -1e9);
  const AVStream* st = s.fmt->streams[s.video_index];
  auto pkt = ff::make_packet();
  std::vector<double> t;
  while (av_read_frame(s.fmt, pkt.get()) >= 0) {
    if (pkt->stream_index == s.video_index && !(pkt->flags & AV_PKT_FLAG_DISCARD) &&
        pkt->pts != AV_NOPTS_VALUE)
      t.push_back(stream_seconds(pkt->pts, st->time_base) * s.info.time_mapping.video_scale);
    av_packet_unref(pkt.get());
  }
  std::sort(t.begin(), t.end());
  return t;
}

void MediaReader::for_each_frame(const std::function<bool(VideoFrame&)>& visit, double t0_s,
                                 double t1_s, FrameUse use) {
  State& s = *state_;
  const double scale = s.info.time_mapping.video_scale;
  const AVStream* st = s.fmt->streams[s.video_index];
  auto dec = s.open_decoder(s.video_index);
  s.seek(s.video_index, t0_s / scale);
  auto pkt = ff::make_packet();
  auto frame = ff::make_frame();
  int64_t index = 0;
  bool stop = false;
  int64_t decoded = 0;
  auto drain = [&]() {
    while (!stop) {
      const int rc = avcodec_receive_frame(dec.get(), frame.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) throw_input_error(s.name, "video decoding failed: " + ff::error_string(rc));
      ++decoded;
      const int64_t pts = frame->best_effort_timestamp;
      const double t = stream_seconds(pts, st->time_base) * scale;
      if (t >= t0_s - 1e-9 && t <= t1_s + 1e-9) {
        VideoFrame vf{s.to_bgr(frame.get(), t, use == FrameUse::kKept ? &s.blocks : nullptr), t,
                      pts, index++};
        // A B picture references later pictures only where the stream
        // reorders; without reordering (low-delay B) it is predicted from the past.
        vf.bidirectional = frame->pict_type == AV_PICTURE_TYPE_B &&
                           (dec->has_b_frames > 0 || st->codecpar->video_delay > 0);
        if (!visit(vf)) stop = true;
      } else if (t > t1_s) {
        stop = true;
      }
      av_frame_unref(frame.get());
    }
  };
  int read_rc = 0;
  while (!stop && (read_rc = av_read_frame(s.fmt, pkt.get())) >= 0) {
    if (pkt->stream_index == s.video_index) {
      const int rc = avcodec_send_packet(dec.get(), pkt.get());
      if (rc < 0 && rc != AVERROR(EAGAIN) && rc != AVERROR_INVALIDDATA)
        throw_input_error(s.name, "video decoding failed: " + ff::error_string(rc));
      drain();
    }
    av_packet_unref(pkt.get());
  }
  if (!stop) {
    avcodec_send_packet(dec.get(), nullptr);
    drain();
  }
  if (decoded == 0)
    throw_input_error(s.name, "no video frame could be decoded (truncated or corrupt?)");
}

std::vector<VideoFrame> MediaReader::read_video(double t0_s, double t1_s) {
  std::vector<VideoFrame> frames;
  for_each_frame(
      [&](VideoFrame& f) {
        frames.push_back(std::move(f));
        return true;
      },
      t0_s, t1_s, FrameUse::kKept);
  return frames;
}

AudioTrack MediaReader::read_audio(int sample_rate_hz, double t0_s, double t1_s) {
  State& s = *state_;
  if (s.audio_index < 0) throw_input_error(s.name, "has no audio stream");
  if (sample_rate_hz <= 0) throw_input_error("sample rate", "must be positive");
  const double scale = s.info.time_mapping.audio_scale;
  const AVStream* st = s.fmt->streams[s.audio_index];
  auto dec = s.open_decoder(s.audio_index);
  // Start a little early: after a seek the decoder needs a few frames to settle.
  constexpr double kPreRollS = 0.2;
  s.seek(s.audio_index, (t0_s - kPreRollS) / scale);

  // Resample keeping the channel layout; the mono mix is a plain average below.
  const int in_rate = dec->sample_rate;
  const int virtual_in_rate = static_cast<int>(std::lround(in_rate / scale));
  ff::SwrPtr swr;
  int channels = 0;
  AudioTrack track;
  track.sample_rate_hz = sample_rate_hz;
  bool have_start = false;
  auto pkt = ff::make_packet();
  auto frame = ff::make_frame();
  std::vector<float> buf;

  auto append = [&](const uint8_t** in, int in_count) {
    const int cap = swr_get_out_samples(swr.get(), in_count) + 16;
    buf.resize(static_cast<size_t>(cap) * channels);
    uint8_t* out[1] = {reinterpret_cast<uint8_t*>(buf.data())};
    const int got = swr_convert(swr.get(), out, cap, in, in_count);
    if (got < 0) throw_input_error(s.name, "audio resampling failed: " + ff::error_string(got));
    for (int i = 0; i < got; ++i) {
      float acc = 0;
      for (int c = 0; c < channels; ++c) acc += buf[static_cast<size_t>(i * channels + c)];
      track.samples.push_back(acc / static_cast<float>(channels));
    }
  };
  auto drain = [&]() {
    while (true) {
      const int rc = avcodec_receive_frame(dec.get(), frame.get());
      if (rc == AVERROR(EAGAIN) || rc == AVERROR_EOF) return;
      if (rc < 0) throw_input_error(s.name, "audio decoding failed: " + ff::error_string(rc));
      if (!swr) {
        channels = frame->ch_layout.nb_channels;
        SwrContext* raw = nullptr;
        AVChannelLayout layout;
        av_channel_layout_copy(&layout, &frame->ch_layout);
        ff::check(swr_alloc_set_opts2(&raw, &layout, AV_SAMPLE_FMT_FLT, sample_rate_hz, &layout,
                                      static_cast<AVSampleFormat>(frame->format), virtual_in_rate,
                                      0, nullptr),
                  s.name, "audio resampler setup");
        av_channel_layout_uninit(&layout);
        swr.reset(raw);
        ff::check(swr_init(swr.get()), s.name, "audio resampler setup");
      }
      if (!have_start) {
        track.t_start_s = stream_seconds(frame->best_effort_timestamp, st->time_base) * scale;
        have_start = true;
      }
      append(const_cast<const uint8_t**>(frame->extended_data), frame->nb_samples);
      av_frame_unref(frame.get());
    }
  };
  // Stop reading once past the window (plus a margin for resampler latency).
  const double stop_file_s = std::isfinite(t1_s) ? (t1_s + 0.1) / scale : 1e18;
  while (av_read_frame(s.fmt, pkt.get()) >= 0) {
    if (pkt->stream_index == s.audio_index) {
      const double t_pkt = stream_seconds(pkt->pts, st->time_base);
      const int rc = avcodec_send_packet(dec.get(), pkt.get());
      if (rc < 0 && rc != AVERROR(EAGAIN) && rc != AVERROR_INVALIDDATA)
        throw_input_error(s.name, "audio decoding failed: " + ff::error_string(rc));
      drain();
      if (pkt->pts != AV_NOPTS_VALUE && t_pkt > stop_file_s) {
        av_packet_unref(pkt.get());
        break;
      }
    }
    av_packet_unref(pkt.get());
  }
  avcodec_send_packet(dec.get(), nullptr);
  drain();
  if (swr) append(nullptr, 0);
  if (!have_start || track.samples.empty())
    throw_input_error(s.name, "audio stream holds no decodable samples");

  // Crop to the requested window on the sample grid.
  const int64_t first = std::isfinite(t0_s) ? std::max<int64_t>(0, track.sample_at(t0_s)) : 0;
  const int64_t last =
      std::isfinite(t1_s)
          ? std::min<int64_t>(static_cast<int64_t>(track.samples.size()), track.sample_at(t1_s) + 1)
          : static_cast<int64_t>(track.samples.size());
  if (first > 0 || last < static_cast<int64_t>(track.samples.size())) {
    if (first >= last) {
      track.samples.clear();
    } else {
      track.samples =
          std::vector<float>(track.samples.begin() + first, track.samples.begin() + last);
    }
    track.t_start_s = track.time_of_sample_s(first);
  }
  return track;
}

MediaInfo probe_media(const fs::path& path, MediaReaderOptions options) {
  return MediaReader(path, options).info();
}

}  // namespace fbd::io
