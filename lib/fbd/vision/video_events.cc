#include "fbd/vision/video_events.h"

#include <algorithm>

#include "fbd/core/error.h"
#include "fbd/core/log.h"

namespace fbd::vision {

namespace {

void check_frames(const std::vector<ObjectFrame>& frames) {
  for (size_t i = 0; i < frames.size(); ++i) {
    const ObjectFrame& f = frames[i];
    if (f.bgr.empty() || f.bgr.type() != CV_8UC3)
      throw_input_error("video events", "frame " + std::to_string(i) + " is not a BGR image");
    if (f.bgr.size() != frames[0].bgr.size())
      throw_input_error("video events", "frame " + std::to_string(i) + " differs in size");
    if (!f.mask.empty() && (f.mask.size() != f.bgr.size() || f.mask.type() != CV_8UC1))
      throw_input_error("video events",
                        "mask of frame " + std::to_string(i) + " is not 8-bit of the frame size");
    if (i > 0 && !(f.t_s > frames[i - 1].t_s))
      throw_input_error("video events",
                        "frame times are not increasing at frame " + std::to_string(i));
  }
}

}  // namespace

std::vector<double> object_sample_times(const std::vector<ObjectFrame>& frames,
                                        const std::vector<cv::Point2d>& positions,
                                        const std::vector<bool>& valid,
                                        const FineOptions& options) {
  // With a rolling shutter the object's rows are read up to a whole readout
  // after row 0, which at 240 fps is about one frame: a contact can fall
  // before the object's rows of the frame whose row 0 precedes it. The coarse
  // stage must order frames by when the object itself was seen.
  std::vector<double> t(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    const double rows = frames[i].bgr.rows > 0 ? frames[i].bgr.rows : 1;
    const double row = valid[i] ? positions[i].y : 0.5 * rows;
    t[i] = frames[i].t_s + 0.5 * options.exposure_s + options.readout_s * row / rows;
  }
  for (size_t i = 1; i < t.size(); ++i)
    if (!(t[i] > t[i - 1])) {
      // A readout longer than the frame gap: fall back to the frames' own order.
      for (size_t j = 0; j < t.size(); ++j) t[j] = frames[j].t_s + 0.5 * options.exposure_s;
      break;
    }
  return t;
}

namespace {

// The frames at `index`, in that order.
std::vector<ObjectFrame> frames_at(const std::vector<ObjectFrame>& frames,
                                   const std::vector<int>& index) {
  std::vector<ObjectFrame> out;
  out.reserve(index.size());
  for (int i : index) out.push_back(frames[static_cast<size_t>(i)]);
  return out;
}

// An event of the frames at `index` numbered among the whole's.
void renumber(VideoEvent& e, const std::vector<int>& index) {
  e.frame_before = index[static_cast<size_t>(e.frame_before)];
  e.frame_after = index[static_cast<size_t>(e.frame_after)];
}

// The fine stage on the frames that show the object's motion around the
// window's split. A frame the encoder interpolated from references on both
// sides of the split (reference_span.h) shows a small, slow body short of
// where it was; where the body steps little enough a frame for the encoder
// to leave that, and the references lie close enough in time for the paths
// on either side to bridge the gap left, the window's other frames take its
// place.
FineResult fine_stage(const std::vector<ObjectFrame>& frames, const CollisionWindow& w,
                      OpticalFlow& flow, const VideoEventOptions& options) {
  // Exact masks were drawn on the scene, not read from the coded pictures.
  if (options.max_interpolated_span_s <= 0 || options.fine.masks_exact)
    return intersect_motion(frames, w, flow, options.fine);
  const double t0 = frames[static_cast<size_t>(w.frame_before)].t_s;
  const double t1 = frames[static_cast<size_t>(w.frame_after)].t_s;
  // A body that steps farther than this a frame leaves a prediction error
  // the encoder codes (its interpolation is pixels off).
  if (w.speed_in_px_s * (t1 - t0) > options.max_interpolated_step_px)
    return intersect_motion(frames, w, flow, options.fine);
  std::vector<int> kept;
  for (size_t i = 0; i < frames.size(); ++i) {
    const ReferenceSpan& r = frames[i].references;
    if (!r.covers(t0, t1) || r.to_s - r.from_s > options.max_interpolated_span_s)
      kept.push_back(static_cast<int>(i));
  }
  FineResult whole = intersect_motion(frames, w, flow, options.fine);
  // Leaving frames out refines the time of a contact the whole track shows;
  // it takes evidence away, so it never makes one.
  if (kept.size() == frames.size() || !whole.found) return whole;
  // The fits see as many frames as they would have: the frames left out
  // are made up for by others on both sides.
  const int left_out = static_cast<int>(frames.size() - kept.size());
  CollisionWindow sub = w;
  sub.side_frames = std::max(w.side_frames, options.fine.k) + (left_out + 1) / 2;
  sub.frame_before = sub.frame_after = -1;
  for (size_t j = 0; j < kept.size(); ++j) {
    if (kept[j] <= w.frame_before) sub.frame_before = static_cast<int>(j);
    if (kept[j] >= w.frame_after && sub.frame_after < 0) sub.frame_after = static_cast<int>(j);
  }
  if (sub.frame_before < 0 || sub.frame_after < 0) return whole;
  FineResult r = intersect_motion(frames_at(frames, kept), sub, flow, options.fine);
  if (!r.found) {
    log::debug("video events: frames ", w.frame_before, "-", w.frame_after, ": timed with the ",
               left_out, " frame(s) the encoder interpolated across it (none found without them)");
    return whole;
  }
  log::debug("video events: frames ", w.frame_before, "-", w.frame_after, ": ", left_out,
             " frame(s) the encoder interpolated across it left out (",
             1e3 * (r.event.t_video_s - whole.event.t_video_s), " ms)");
  renumber(r.event, kept);
  return r;
}

// The two stages on frames whose positions are final.
// `index` numbers the frames in the notes (the caller's frames, where these
// are a subset of them).
VideoEventResult detect_events(const std::vector<ObjectFrame>& frames,
                               const std::vector<bool>& valid, OpticalFlow& flow,
                               const VideoEventOptions& options, const std::vector<int>& index) {
  VideoEventResult result;
  std::vector<cv::Point2d> positions(frames.size());
  std::vector<double> t_s(frames.size());
  for (size_t i = 0; i < frames.size(); ++i)
    if (valid[i]) positions[i] = object_centroid(frames[i]);
  t_s = object_sample_times(frames, positions, valid, options.fine);  // rows as read out
  for (size_t i = 0; i < frames.size(); ++i)
    if (valid[i]) positions[i] = in_reference(frames[i], positions[i]);
  if (frames.size() < 4) {
    result.reason = "too few frames (" + std::to_string(frames.size()) + ")";
    return result;
  }
  const CoarseResult coarse = find_collision_windows(positions, t_s, valid, options.coarse);
  if (coarse.windows.empty()) {
    result.reason = coarse.reason;
    return result;
  }
  const int n = static_cast<int>(frames.size());
  for (const CollisionWindow& found : coarse.windows) {
    // A split a frame off (jittery positions, or a rolling shutter that
    // reads the object after the contact) shows as motions that meet outside
    // the window: move it toward where they met, at most two frames.
    CollisionWindow w = found;
    FineResult fine = fine_stage(frames, w, flow, options);
    for (int moved = 0; !fine.found && fine.shift != 0 && !w.rests_after && moved < 2; ++moved) {
      const int e = w.frame_before + fine.shift;
      if (e < 0 || e + 1 >= n || std::abs(e - found.frame_before) > 2) break;
      w.frame_before = e;
      w.frame_after = e + 1;
      FineResult next = fine_stage(frames, w, flow, options);
      if (!next.found && next.shift == -fine.shift) break;  // no window holds the meeting
      fine = std::move(next);
    }
    if (fine.found) {
      result.events.push_back(fine.event);
    } else {
      const std::string note = "frames " + std::to_string(index[w.frame_before]) + "-" +
                               std::to_string(index[w.frame_after]) + ": " + fine.reason;
      log::debug("video events: ", note);
      result.skipped.push_back(note);
    }
  }
  // Two windows moved onto one contact give it twice: keep the surer one.
  std::sort(result.events.begin(), result.events.end(),
            [](const VideoEvent& a, const VideoEvent& b) { return a.t_video_s < b.t_video_s; });
  std::vector<VideoEvent> kept;
  for (const VideoEvent& ev : result.events) {
    if (!kept.empty() && ev.frame_before <= kept.back().frame_after &&
        ev.frame_after >= kept.back().frame_before) {
      if (ev.uncertainty_s < kept.back().uncertainty_s) kept.back() = ev;
      continue;
    }
    kept.push_back(ev);
  }
  result.events.swap(kept);
  if (result.events.empty())
    result.reason = result.skipped.empty() ? "no event" : result.skipped.front();
  return result;
}

}  // namespace

VideoEventResult detect_video_events(const std::vector<ObjectFrame>& frames,
                                     const VideoEventOptions& options) {
  auto flow = make_optical_flow(options.flow);
  return detect_video_events(frames, *flow, options);
}

VideoEventResult detect_video_events(const std::vector<ObjectFrame>& frames, OpticalFlow& flow,
                                     const VideoEventOptions& options) {
  check_frames(frames);
  std::vector<bool> valid(frames.size());
  for (size_t i = 0; i < frames.size(); ++i) valid[i] = object_in_view(frames[i]);
  // Exact masks (hand-drawn, simulated) already give the object's centre.
  std::vector<ObjectFrame> refined = frames;
  VideoEventOptions used = options;
  if (options.refine_positions && !options.fine.masks_exact) {
    const RegisteredTrack track = register_object(frames, valid, options.registration);
    int seen = 0, matched = 0;
    for (size_t i = 0; i < frames.size(); ++i)
      if (valid[i] && !frames[i].mask.empty()) {
        refined[i].position = track.positions[i];
        ++seen;
        matched += track.registered[i];
      }
    // Where the object's whole image registered, the centroid track follows
    // those positions: per-pixel flow over the same frames only adds the
    // noise of its own matching (on the independent generator's clips it
    // found fewer contacts in all, with more false ones).
    if (used.fine.track == TrackSource::kAuto && seen > 0 && 2 * matched >= seen)
      used.fine.track = TrackSource::kCentroid;
  }
  // Frames whose object the encoder copied while it moved are left out
  // altogether: both stages then see the motion only where the video shows it.
  const std::vector<bool> frozen = frozen_frames(refined, valid, used.repeats);
  std::vector<int> index;  // of each frame shown to the stages among `frames`
  std::vector<int> left_out;
  for (size_t i = 0; i < frames.size(); ++i)
    (frozen[i] ? left_out : index).push_back(static_cast<int>(i));
  if (left_out.empty()) return detect_events(refined, valid, flow, used, index);
  std::vector<bool> shown_valid;
  for (int i : index) shown_valid.push_back(valid[static_cast<size_t>(i)]);
  VideoEventResult r = detect_events(frames_at(refined, index), shown_valid, flow, used, index);
  for (VideoEvent& e : r.events) renumber(e, index);
  if (!r.found())
    r.reason += " (" + std::to_string(left_out.size()) + " frames the encoder copied left out)";
  r.copied_frames = std::move(left_out);
  return r;
}

}  // namespace fbd::vision
