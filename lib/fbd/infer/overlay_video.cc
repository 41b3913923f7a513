#include "fbd/infer/overlay_video.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <string>
#include <vector>

#include "fbd/core/strprintf.h"
#include "fbd/core/time_base.h"
#include "fbd/infer/drawing_style.h"
#include "fbd/infer/output_path.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/media_writer.h"

namespace fbd::infer {
namespace {

const cv::Scalar kBox{0, 220, 0}, kContact{40, 40, 230}, kOnset{0, 220, 255};
const cv::Scalar kShade{30, 30, 30};

// One impact as drawn: the first of its events (highest rate) places the
// contact; every event of it gets a line of text.
struct Shown {
  int index = 0;
  double t_contact_s = 0, t_contact_frame_s = 0;
  std::optional<double> t_onset_s, t_onset_frame_s;
  cv::Rect box;  // the measurement's, source pixels
  const ObjectTrace* trace = nullptr;
  std::vector<std::string> lines;
};

double nearest(const std::vector<double>& times, double t) {
  double best = t, best_dt = 1e300;
  for (double u : times)
    if (std::abs(u - t) < best_dt) best = u, best_dt = std::abs(u - t);
  return best;
}

std::vector<Shown> shown_events(const Measurement& m, const std::vector<double>& frame_times) {
  std::vector<Shown> out;
  for (const MeasuredEvent& e : m.events) {
    if (!e.t_video_s) continue;
    auto it =
        std::find_if(out.begin(), out.end(), [&](const Shown& s) { return s.index == e.index; });
    if (it == out.end()) {
      Shown s;
      s.index = e.index;
      s.t_contact_s = *e.t_video_s;
      s.t_contact_frame_s = nearest(frame_times, s.t_contact_s);
      s.box = {e.box[0], e.box[1], e.box[2], e.box[3]};
      for (const EventTrace& t : m.traces)
        if (t.index == e.index && t.method == e.method) s.trace = &t.object;
      out.push_back(s);
      it = out.end() - 1;
    }
    if (e.t_audio_s && !it->t_onset_s) {
      it->t_onset_s = e.t_audio_s;
      it->t_onset_frame_s = nearest(frame_times, *e.t_audio_s);
    }
    std::string line = "impact " + std::to_string(e.index) + ": ";
    line += e.depth_m ? strprintf("%.2f", *e.depth_m) + " +/- " +
                            strprintf("%.2f", e.uncertainty_m) + " m"
                      : std::string("no depth");
    line += "  " + e.method + ", " + std::to_string(e.fps) + " fps";
    if (!e.quality.empty()) line += ", " + e.quality;
    it->lines.push_back(line);
  }
  return out;
}

// The object's box in the frame at `t_s`, when the trace holds that frame.
cv::Rect traced_box(const ObjectTrace* trace, double t_s, double tol_s) {
  if (!trace) return {};
  for (size_t k = 0; k < trace->size(); ++k)
    if (trace->found[k] && std::abs(trace->t_s[k] - t_s) <= tol_s) return trace->box_px[k];
  return {};
}

class Painter {
 public:
  Painter(cv::Mat& img, double scale) : img_(img), scale_(scale) {
    font_ = std::clamp(img.rows / 720.0 * 0.8, 0.32, 1.4);
    thick_ = std::max(1, static_cast<int>(std::lround(font_ * 2)));
  }
  cv::Rect to_out(const cv::Rect& r) const {
    return {static_cast<int>(std::lround(r.x * scale_)),
            static_cast<int>(std::lround(r.y * scale_)),
            std::max(1, static_cast<int>(std::lround(r.width * scale_))),
            std::max(1, static_cast<int>(std::lround(r.height * scale_)))};
  }
  int line_height() const { return static_cast<int>(std::lround(30 * font_)) + 4; }
  // Text on a dark band so it reads on any picture; `at` is its top left.
  void label(const std::string& s, cv::Point at, const cv::Scalar& colour) {
    int base = 0;
    const cv::Size size = cv::getTextSize(s, kFont, font_, thick_, &base);
    at.x = std::clamp(at.x, 0, std::max(0, img_.cols - size.width - 4));
    at.y = std::clamp(at.y, 0, std::max(0, img_.rows - size.height - base - 4));
    cv::rectangle(img_, {at.x, at.y, size.width + 4, size.height + base + 4}, kShade, cv::FILLED);
    cv::putText(img_, s, {at.x + 2, at.y + size.height + 2}, kFont, font_, colour, thick_,
                cv::LINE_AA);
  }
  void box(const cv::Rect& source_box, const cv::Scalar& colour) {
    cv::rectangle(img_, to_out(source_box), colour, std::max(2, thick_));
  }
  void border(const cv::Scalar& colour) {
    const int t = std::max(4, img_.rows / 60);
    cv::rectangle(img_, {0, 0, img_.cols, img_.rows}, colour, 2 * t);
  }

 private:
  cv::Mat& img_;
  double scale_;
  double font_ = 0.5;
  int thick_ = 1;
};

}  // namespace

void write_overlay(const std::filesystem::path& path, const Measurement& m,
                   const OverlayOptions& options) {
  check_output_path(path, {".mp4", ".mov"});
  io::MediaReader reader(m.clip);
  const io::VideoStreamInfo& video = *reader.info().video;
  const std::vector<double> times = reader.frame_times_s();
  const double scale = std::min(1.0, static_cast<double>(options.max_width_px) / video.width);
  const cv::Size scaled(static_cast<int>(std::lround(video.width * scale)),
                        static_cast<int>(std::lround(video.height * scale)));
  const cv::Size out_size(scaled.width + scaled.width % 2, scaled.height + scaled.height % 2);
  const double period_s = times.size() >= 2 ? FrameTimeline(times).median_period_s() : 1.0 / 30;

  io::MediaWriterConfig wc;
  wc.width = out_size.width;
  wc.height = out_size.height;
  wc.frame_rate = {std::max(1, static_cast<int>(std::lround(1.0 / period_s))), 1};
  wc.crf = options.crf;
  wc.audio_codec = reader.has_audio() ? io::AudioCodec::kAac : io::AudioCodec::kNone;
  io::AudioTrack track;
  if (reader.has_audio()) track = reader.read_audio(wc.sample_rate_hz);
  io::MediaWriter writer(path, wc);

  // The output's audio starts at t = 0 of the clip's timeline, as the source's does.
  const double t_shift_s = times.empty() ? 0.0 : std::min(0.0, times.front());
  const int64_t audio_offset =
      static_cast<int64_t>(std::lround((track.t_start_s - t_shift_s) * wc.sample_rate_hz));
  int64_t audio_written = 0;
  // Written along with the frames, up to the output sample `until` and no
  // further than the track's end.
  auto audio_until = [&](int64_t until) {
    if (wc.audio_codec == io::AudioCodec::kNone) return;
    const int64_t end = std::min(until, audio_offset + static_cast<int64_t>(track.samples.size()));
    std::vector<float> chunk;
    for (; audio_written < end; ++audio_written) {
      const int64_t src = audio_written - audio_offset;
      chunk.push_back(src >= 0 && src < static_cast<int64_t>(track.samples.size())
                          ? track.samples[static_cast<size_t>(src)]
                          : 0.f);
    }
    if (!chunk.empty()) writer.write_audio(chunk.data(), chunk.size());
  };

  const std::vector<Shown> shown = shown_events(m, times);
  const double same_frame_s = 0.25 * period_s;
  cv::Mat out(out_size, CV_8UC3, cv::Scalar::all(0));
  reader.for_each_frame([&](io::VideoFrame& f) {
    if (out_size != scaled) out.setTo(cv::Scalar::all(0));  // the pad row stays black
    cv::Mat view = out(cv::Rect({0, 0}, scaled));
    // Into the output's own buffer: a copy of another size would not land there.
    if (f.bgr.size() == scaled)
      f.bgr.copyTo(view);
    else
      cv::resize(f.bgr, view, scaled, 0, 0, cv::INTER_AREA);
    Painter paint(out, scale);
    int text_y = 4;
    for (const Shown& s : shown) {
      const double t_end_s = s.t_onset_s.value_or(s.t_contact_s) + options.after_s;
      if (f.t_s < s.t_contact_s - options.before_s || f.t_s > t_end_s) continue;
      const bool contact = std::abs(f.t_s - s.t_contact_frame_s) <= same_frame_s;
      const bool onset = s.t_onset_frame_s && std::abs(f.t_s - *s.t_onset_frame_s) <= same_frame_s;
      cv::Rect box = traced_box(s.trace, f.t_s, same_frame_s);
      if (box.empty() && contact) box = s.box;
      if (!box.empty()) {
        paint.box(box, contact ? kContact : kBox);
        const cv::Rect b = paint.to_out(box);
        if (contact)
          paint.label("CONTACT t=" + strprintf("%.4f", s.t_contact_s) + " s",
                      {b.x, b.y - paint.line_height() - 2}, kContact);
      }
      if (contact) paint.border(kContact);
      if (onset) {
        paint.border(kOnset);
        paint.label("SOUND t=" + strprintf("%.4f", *s.t_onset_s) + " s",
                    {out.cols / 2, out.rows - 2 * paint.line_height() - 8}, kOnset);
      }
      for (const std::string& line : s.lines) {
        paint.label(line, {8, text_y + 4}, kWhite);
        text_y += paint.line_height();
      }
    }
    paint.label("t=" + strprintf("%.4f", f.t_s) + " s", {8, out.rows - paint.line_height() - 8},
                kWhite);
    const double t_out_s = f.t_s - t_shift_s;
    audio_until(std::lround((t_out_s + 0.1) * wc.sample_rate_hz));
    writer.write_frame(out, t_out_s);
    return true;
  });
  audio_until(std::numeric_limits<int64_t>::max());
  writer.finish();
}

}  // namespace fbd::infer
