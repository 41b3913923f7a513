#include "fbd/infer/timeline_plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/strprintf.h"
#include "fbd/infer/drawing_style.h"
#include "fbd/infer/output_path.h"
#include "fbd/io/media_reader.h"

namespace fbd::infer {
namespace {

const cv::Scalar kBlack{0, 0, 0}, kGrid{225, 225, 225};
const cv::Scalar kWave{110, 110, 110}, kSample{70, 70, 70}, kText{30, 30, 30};
constexpr double kSmall = 0.42, kTitle = 0.55;
constexpr int kLeft = 80, kRight = 20;
constexpr int kLegend = 300;  // right of an event's panel

void text(cv::Mat& img, const std::string& s, cv::Point at, double scale = kSmall,
          const cv::Scalar& colour = kText, int thickness = 1) {
  cv::putText(img, s, at, kFont, scale, colour, thickness, cv::LINE_AA);
}

int text_width(const std::string& s, double scale = kSmall) {
  int base = 0;
  return cv::getTextSize(s, kFont, scale, 1, &base).width;
}

// A plot area: data (x, y) to pixels, y up unless `y_down` (image rows).
struct Axes {
  cv::Rect area;
  double x0 = 0, x1 = 1, y0 = 0, y1 = 1;
  bool y_down = false;
  int px(double x) const {
    return area.x + static_cast<int>(std::lround((x - x0) / (x1 - x0) * (area.width - 1)));
  }
  int py(double y) const {
    const double f = (y - y0) / (y1 - y0);
    return area.y + static_cast<int>(std::lround((y_down ? f : 1 - f) * (area.height - 1)));
  }
  cv::Point at(double x, double y) const { return {px(x), py(y)}; }
};

// A step of 1, 2 or 5 × 10^n giving about `target` ticks over `range`.
double nice_step(double range, int target) {
  const double raw = range / std::max(1, target);
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * mag) return m * mag;
  return 10 * mag;
}

std::string tick_label(double v, double step) {
  const int decimals = std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
  char f[16];
  std::snprintf(f, sizeof f, "%%.%df", decimals);
  return strprintf(f, std::abs(v) < step * 1e-6 ? 0.0 : v);
}

void x_ticks(cv::Mat& img, const Axes& a, const std::string& unit, bool labels) {
  const double step = nice_step(a.x1 - a.x0, 8);
  for (double x = std::ceil(a.x0 / step) * step; x <= a.x1 + 1e-12; x += step) {
    const int p = a.px(x);
    cv::line(img, {p, a.area.y}, {p, a.area.br().y - 1}, kGrid, 1);
    cv::line(img, {p, a.area.br().y}, {p, a.area.br().y + 4}, kBlack, 1);
    if (labels) {
      const std::string s = tick_label(x, step);
      text(img, s, {p - text_width(s) / 2, a.area.br().y + 17});
    }
  }
  if (labels) text(img, unit, {a.area.br().x - text_width(unit), a.area.br().y + 32});
}

void y_ticks(cv::Mat& img, const Axes& a, const std::string& unit) {
  const double step = nice_step(a.y1 - a.y0, 4);
  for (double y = std::ceil(a.y0 / step) * step; y <= a.y1 + 1e-12; y += step) {
    const int p = a.py(y);
    cv::line(img, {a.area.x, p}, {a.area.br().x - 1, p}, kGrid, 1);
    cv::line(img, {a.area.x - 4, p}, {a.area.x, p}, kBlack, 1);
    const std::string s = tick_label(y, step);
    text(img, s, {a.area.x - 8 - text_width(s), p + 5});
  }
  text(img, unit, {4, a.area.y + 12});
}

void frame_box(cv::Mat& img, const Axes& a) {
  cv::rectangle(img, a.area, kBlack, 1);
}

void dashed_vertical(cv::Mat& img, int x, int y0, int y1, const cv::Scalar& colour) {
  for (int y = y0; y < y1; y += 8) cv::line(img, {x, y}, {x, std::min(y + 4, y1)}, colour, 2);
}

// The waveform as a min/max envelope per pixel column, scaled to its peak.
void draw_waveform(cv::Mat& img, const Axes& a, const io::AudioTrack& track) {
  if (track.samples.empty() || track.sample_rate_hz <= 0) return;
  const auto n = static_cast<int64_t>(track.samples.size());
  const int64_t i0 = std::clamp<int64_t>(track.sample_at(a.x0), 0, n);
  const int64_t i1 = std::clamp<int64_t>(track.sample_at(a.x1), 0, n);
  float peak = 1e-6f;
  for (int64_t i = i0; i < i1; ++i) peak = std::max(peak, std::abs(track.samples[i]));
  const double dt = (a.x1 - a.x0) / a.area.width;
  const int mid = a.area.y + a.area.height / 2;
  cv::line(img, {a.area.x, mid}, {a.area.br().x - 1, mid}, kGrid, 1);
  for (int c = 0; c < a.area.width; ++c) {
    const double t = a.x0 + c * dt;
    int64_t j0 = std::clamp<int64_t>(track.sample_at(t), 0, n);
    const int64_t j1 = std::clamp<int64_t>(track.sample_at(t + dt), j0 + 1, n);
    if (j0 >= n) break;
    float lo = track.samples[j0], hi = lo;
    for (int64_t j = j0; j < j1; ++j)
      lo = std::min(lo, track.samples[j]), hi = std::max(hi, track.samples[j]);
    const int half = a.area.height / 2 - 2;
    cv::line(img, {a.area.x + c, mid - static_cast<int>(hi / peak * half)},
             {a.area.x + c, mid - static_cast<int>(lo / peak * half)}, kWave, 1);
  }
}

// The onset this impact's sound was heard at, from any method that has one.
std::optional<double> onset_of(const Measurement& m, int index) {
  for (const MeasuredEvent& e : m.events)
    if (e.index == index && e.t_audio_s) return e.t_audio_s;
  return std::nullopt;
}

const EventTrace* trace_of(const Measurement& m, const MeasuredEvent& e) {
  for (const EventTrace& t : m.traces)
    if (t.index == e.index && t.method == e.method) return &t;
  return nullptr;
}

std::string model_name(vision::FitModel fit) {
  switch (fit) {
    case vision::FitModel::kLinear:
      return "lines";
    case vision::FitModel::kQuadratic:
      return "parabolas";
    default:
      return "parabolas, one acceleration";
  }
}

void draw_overview(cv::Mat& img, cv::Rect area, const Measurement& m, const io::AudioTrack& track) {
  Axes a;
  a.area = area;
  a.x0 = track.t_start_s;
  a.x1 = track.t_start_s + std::max(track.duration_s(), 1e-3);
  a.y0 = -1, a.y1 = 1;
  x_ticks(img, a, "time (s)", true);
  draw_waveform(img, a, track);
  int last_label_px = -1000;
  for (const MeasuredEvent& e : m.events) {
    if (e.t_video_s) dashed_vertical(img, a.px(*e.t_video_s), area.y, area.br().y, kPlotContact);
    if (e.t_audio_s) dashed_vertical(img, a.px(*e.t_audio_s), area.y, area.br().y, kPlotOnset);
    const int p = a.px(e.t_video_s.value_or(e.t_audio_s.value_or(a.x0)));
    if (p - last_label_px > 30) {
      text(img, "#" + std::to_string(e.index), {p + 3, area.y + 14});
      last_label_px = p;
    }
  }
  frame_box(img, a);
  text(img, "sound", {4, area.y + 12});
}

// One event: the track with its fits above, the sound below, one time axis.
void draw_event(cv::Mat& img, cv::Rect track_area, cv::Rect wave_area, const Measurement& m,
                const MeasuredEvent& e, const io::AudioTrack& track) {
  const double t_c = e.t_video_s.value_or(0);
  const std::optional<double> t_o = onset_of(m, e.index);
  const EventTrace* trace = trace_of(m, e);
  const ContactSplit* split = trace ? trace->at_fps(e.fps) : nullptr;
  const TraceFit fit = split ? fit_trace(trace->object, *split) : TraceFit{};

  std::string title =
      "impact " + std::to_string(e.index) + "  " + e.method + "  " + std::to_string(e.fps) + " fps";
  if (e.depth_m)
    title += "   depth " + strprintf("%.2f", *e.depth_m) + " +/- " +
             strprintf("%.2f", e.uncertainty_m) + " m";
  if (!e.quality.empty()) title += "  (" + e.quality + ")";
  if (t_o) title += "   delay " + strprintf("%.2f", (*t_o - t_c) * 1e3) + " ms";
  text(img, title, {kLeft, track_area.y - 10}, kTitle, kBlack, 1);

  // Time span: the contact and onset with a few of the rate's frames each side.
  const double pad_s = std::max(0.03, 5.0 / std::max(1, e.fps));
  double lo = t_c - pad_s, hi = std::max(t_c, t_o.value_or(t_c)) + pad_s;
  if (fit.ok) {
    lo = std::min(lo, trace->object.t_s[fit.before.front()] - 0.2 * pad_s);
    hi = std::max(hi, trace->object.t_s[fit.after.back()] + 0.2 * pad_s);
  }

  // The coordinate the contact changes most; without a fit, the one that moves most.
  int axis = 1;
  if (fit.ok) {
    const cv::Point2d dv =
        fit.meeting.after.velocity(fit.meeting.tau) - fit.meeting.before.velocity(fit.meeting.tau);
    axis = std::abs(dv.x) > std::abs(dv.y) ? 0 : 1;
  }
  auto coord = [&](const cv::Point2d& p) { return axis == 0 ? p.x : p.y; };
  double y_lo = 1e300, y_hi = -1e300;
  std::vector<size_t> shown;
  if (trace) {
    if (!fit.ok) {
      double rx[2] = {1e300, -1e300}, ry[2] = {1e300, -1e300};
      for (size_t k = 0; k < trace->object.size(); ++k)
        if (trace->object.found[k]) {
          const cv::Point2d p = trace->object.centroid_px[k];
          rx[0] = std::min(rx[0], p.x), rx[1] = std::max(rx[1], p.x);
          ry[0] = std::min(ry[0], p.y), ry[1] = std::max(ry[1], p.y);
        }
      axis = rx[1] - rx[0] > ry[1] - ry[0] ? 0 : 1;
    }
    for (size_t k = 0; k < trace->object.size(); ++k) {
      const double t = trace->object.t_s[k];
      if (!trace->object.found[k] || t < lo || t > hi) continue;
      shown.push_back(k);
      y_lo = std::min(y_lo, coord(trace->object.centroid_px[k]));
      y_hi = std::max(y_hi, coord(trace->object.centroid_px[k]));
    }
  }
  if (fit.ok) {
    const double v = coord(fit.meeting.before.at(fit.meeting.tau));
    y_lo = std::min(y_lo, v), y_hi = std::max(y_hi, v);
  }
  if (!(y_hi >= y_lo)) y_lo = 0, y_hi = 1;
  const double y_pad = std::max(2.0, 0.12 * (y_hi - y_lo));
  Axes a;
  a.area = track_area;
  a.x0 = lo, a.x1 = hi;
  a.y0 = y_lo - y_pad, a.y1 = y_hi + y_pad;
  a.y_down = axis == 1;  // image rows grow downwards: keep the picture's up
  x_ticks(img, a, "", false);
  y_ticks(img, a, axis == 0 ? "x (px)" : "y (px)");

  cv::Mat roi = img(track_area);  // paths and samples stay inside the panel
  auto draw_path = [&](const vision::Path& path, double t0, double t1, const cv::Scalar& colour) {
    std::vector<cv::Point> pts;
    for (int i = 0; i <= 100; ++i) {
      const double t = t0 + (t1 - t0) * i / 100.0;
      pts.push_back(a.at(t, coord(path.at(t - fit.t_ref_s))) - track_area.tl());
    }
    cv::polylines(roi, pts, false, colour, 2, cv::LINE_AA);
  };
  for (size_t k : shown)
    cv::circle(roi,
               a.at(trace->object.t_s[k], coord(trace->object.centroid_px[k])) - track_area.tl(), 3,
               kSample, cv::FILLED, cv::LINE_AA);
  if (fit.ok) {
    draw_path(fit.meeting.before, trace->object.t_s[fit.before.front()], fit.t_meet_s,
              kPlotFitBefore);
    draw_path(fit.meeting.after, fit.t_meet_s, trace->object.t_s[fit.after.back()], kPlotFitAfter);
    cv::drawMarker(
        roi, a.at(fit.t_meet_s, coord(fit.meeting.before.at(fit.meeting.tau))) - track_area.tl(),
        kPlotMeeting, cv::MARKER_TILTED_CROSS, 16, 2, cv::LINE_AA);
  }

  Axes w;
  w.area = wave_area;
  w.x0 = lo, w.x1 = hi, w.y0 = -1, w.y1 = 1;
  x_ticks(img, w, "time (s)", true);
  draw_waveform(img, w, track);
  text(img, "sound", {4, wave_area.y + 12});
  for (const Axes* ax : {&a, &w}) {
    if (e.t_video_s) dashed_vertical(img, ax->px(t_c), ax->area.y, ax->area.br().y, kPlotContact);
    if (t_o && *t_o <= hi)
      dashed_vertical(img, ax->px(*t_o), ax->area.y, ax->area.br().y, kPlotOnset);
    frame_box(img, *ax);
  }
  if (t_o && a.px(*t_o) - a.px(t_c) > 14) {
    const int y = wave_area.y + 10;
    const double tip = 6.0 / (a.px(*t_o) - a.px(t_c));  // heads of 6 px
    cv::arrowedLine(img, {a.px(t_c), y}, {a.px(*t_o), y}, kBlack, 1, cv::LINE_AA, 0, tip);
    cv::arrowedLine(img, {a.px(*t_o), y}, {a.px(t_c), y}, kBlack, 1, cv::LINE_AA, 0, tip);
  }

  // Legend, right of the panel, where it hides no data.
  int ly = track_area.y + 16;
  const int lx = track_area.br().x + 12;
  auto entry = [&](const cv::Scalar& colour, const std::string& s, int kind) {
    if (kind == 0) cv::line(img, {lx, ly - 4}, {lx + 18, ly - 4}, colour, 2, cv::LINE_AA);
    if (kind == 1) cv::drawMarker(img, {lx + 9, ly - 4}, colour, cv::MARKER_TILTED_CROSS, 10, 2);
    if (kind == 2) cv::circle(img, {lx + 9, ly - 4}, 3, colour, cv::FILLED, cv::LINE_AA);
    if (kind == 3) cv::line(img, {lx + 9, ly - 10}, {lx + 9, ly + 2}, colour, 2);
    text(img, s, {lx + 24, ly});
    ly += 15;
  };
  if (!trace) {
    text(img, "no object track kept", {lx, ly});
    return;
  }
  entry(kSample, "object centroid, every frame", 2);
  if (fit.ok) {
    entry(kPlotFitBefore, "fit before the contact", 0);
    entry(kPlotFitAfter, "fit after it", 0);
    text(img, "(model: " + model_name(split->fit) + ")", {lx + 24, ly});
    ly += 15;
    entry(kPlotMeeting, "paths meet t=" + strprintf("%.4f", fit.t_meet_s) + " s", 1);
  } else {
    text(img, "too few frames to fit paths", {lx, ly});
    ly += 15;
  }
  if (e.t_video_s) entry(kPlotContact, "contact (measured) t=" + strprintf("%.4f", t_c) + " s", 3);
  if (t_o) entry(kPlotOnset, "sound onset t=" + strprintf("%.4f", *t_o) + " s", 3);
}

}  // namespace

cv::Mat draw_timeline_plot(const Measurement& m, const io::AudioTrack& track,
                           const TimelinePlotOptions& options) {
  const int width = std::max(kLeft + kRight + kLegend + 300, options.width_px);
  const int header_h = 56, overview_h = 120, overview_gap = 50;
  const int title_h = 34, track_h = 220, wave_h = 70, panel_gap = 46;
  const int panels =
      std::min<int>(static_cast<int>(m.events.size()), std::max(0, options.max_panels));
  const int height = header_h + overview_h + overview_gap +
                     panels * (title_h + track_h + 6 + wave_h + panel_gap) + (panels == 0 ? 30 : 0);
  cv::Mat img(height, width, CV_8UC3, kWhite);

  std::string clip = std::filesystem::path(m.clip).filename().string();
  text(img, clip, {kLeft, 22}, kTitle + 0.1, kBlack, 1);
  std::string line = std::to_string(m.impacts) + " impact(s), " + std::to_string(m.events.size()) +
                     " measured event(s)";
  if (panels < static_cast<int>(m.events.size()))
    line += " (the first " + std::to_string(panels) + " drawn)";
  line += "   speed of sound " + strprintf("%.1f", m.speed_of_sound_mps) + " m/s at " +
          strprintf("%.1f", m.temperature_c) + " C   audio-video offset " +
          strprintf("%.2f", m.av_offset_s * 1e3) + " ms (" + m.offset_source + ")";
  text(img, line, {kLeft, 44});

  const int plot_w = width - kLeft - kRight;
  const int event_w = plot_w - kLegend;
  draw_overview(img, {kLeft, header_h, plot_w, overview_h}, m, track);
  if (panels == 0)
    text(img, "no event measured", {kLeft, header_h + overview_h + overview_gap}, kTitle);
  int y = header_h + overview_h + overview_gap;
  for (int i = 0; i < panels; ++i) {
    const cv::Rect track_area{kLeft, y + title_h, event_w, track_h};
    const cv::Rect wave_area{kLeft, track_area.br().y + 6, event_w, wave_h};
    draw_event(img, track_area, wave_area, m, m.events[static_cast<size_t>(i)], track);
    y = wave_area.br().y + panel_gap;
  }
  return img;
}

void write_timeline_plot(const std::filesystem::path& path, const Measurement& m,
                         const TimelinePlotOptions& options) {
  check_output_path(path, {".png"});
  io::MediaReader reader(m.clip);
  const io::AudioTrack track = reader.has_audio() ? reader.read_audio(48000) : io::AudioTrack{};
  const cv::Mat img = draw_timeline_plot(m, track, options);
  AtomicFile file(path);
  bool ok = false;
  try {
    ok = cv::imwrite(file.temp_path().string(), img);
  } catch (const cv::Exception& e) {
    throw_input_error(path.string(), std::string("cannot write: ") + e.what());
  }
  if (!ok) throw_input_error(path.string(), "cannot write (is its folder writable?)");
  file.commit();
}

}  // namespace fbd::infer
