#include "fbd/vision/collision_window.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "fbd/core/error.h"
#include "fbd/core/stats.h"
#include "fbd/vision/motion_fit.h"

namespace fbd::vision {

namespace {

// Lagrange extrapolation to t of the curve through up to three samples.
cv::Point2d extrapolate(const std::vector<double>& ts, const std::vector<cv::Point2d>& ps,
                        double t) {
  cv::Point2d out(0, 0);
  const size_t n = ts.size();
  for (size_t a = 0; a < n; ++a) {
    double w = 1.0;
    for (size_t b = 0; b < n; ++b)
      if (b != a) w *= (t - ts[b]) / (ts[a] - ts[b]);
    out += w * ps[a];
  }
  return out;
}

// Sum of squared residuals of a least-squares line through frames [a, b].
double line_residual(const std::vector<cv::Point2d>& p, const std::vector<double>& t, int a,
                     int b) {
  const int m = b - a + 1;
  double st = 0, stt = 0;
  cv::Point2d sp(0, 0), stp(0, 0);
  for (int i = a; i <= b; ++i) {
    st += t[i], stt += t[i] * t[i], sp += p[i], stp += t[i] * p[i];
  }
  const double det = m * stt - st * st;
  if (det <= 0) return 0.0;
  const cv::Point2d slope = (m * stp - st * sp) / det;
  const cv::Point2d icpt = (sp - slope * st) / m;
  double r = 0;
  for (int i = a; i <= b; ++i) {
    const cv::Point2d d = p[i] - (icpt + slope * t[i]);
    r += d.dot(d);
  }
  return r;
}

// Median of the per-axis second differences (px/s²) over runs of three
// valid frames in which the object moves; zero when there are none.
cv::Point2d steady_acceleration(const std::vector<cv::Point2d>& p, const std::vector<double>& t,
                                const std::vector<bool>& valid, double min_step_px) {
  std::vector<double> ax, ay;
  for (size_t i = 2; i < p.size(); ++i) {
    if (!valid[i] || !valid[i - 1] || !valid[i - 2]) continue;
    if (cv::norm(p[i] - p[i - 1]) < min_step_px || cv::norm(p[i - 1] - p[i - 2]) < min_step_px)
      continue;
    const cv::Point2d v1 = (p[i - 1] - p[i - 2]) / (t[i - 1] - t[i - 2]);
    const cv::Point2d v2 = (p[i] - p[i - 1]) / (t[i] - t[i - 1]);
    const cv::Point2d a = (v2 - v1) / (0.5 * (t[i] - t[i - 2]));
    ax.push_back(a.x);
    ay.push_back(a.y);
  }
  if (ax.size() < 3) return {0, 0};
  return {median(ax), median(ay)};
}

// Velocity (px/s) of the least-squares line through frames [a, b].
cv::Point2d line_slope(const std::vector<cv::Point2d>& p, const std::vector<double>& t, int a,
                       int b) {
  const int m = b - a + 1;
  double st = 0, stt = 0;
  cv::Point2d sp(0, 0), stp(0, 0);
  for (int j = a; j <= b; ++j) st += t[j], stt += t[j] * t[j], sp += p[j], stp += t[j] * p[j];
  return (m * stp - st * sp) / (m * stt - st * st);
}

// Median change of slope between the lines through neighbouring runs of
// `side` frames, over their mid-times' distance (px/s²); zero when fewer
// than three runs.
cv::Point2d steady_acceleration_of_lines(const std::vector<cv::Point2d>& p,
                                         const std::vector<double>& t,
                                         const std::vector<bool>& valid, int side) {
  auto slope = [&](int a, int b, cv::Point2d* v) {
    for (int j = a; j <= b; ++j)
      if (!valid[j]) return false;
    *v = line_slope(p, t, a, b);
    return true;
  };
  std::vector<double> ax, ay;
  const int n = static_cast<int>(p.size());
  for (int j = side; j + side <= n; ++j) {
    cv::Point2d v0, v1;
    if (!slope(j - side, j - 1, &v0) || !slope(j, j + side - 1, &v1)) continue;
    const double dt = 0.5 * (t[j + side - 1] + t[j]) - 0.5 * (t[j - 1] + t[j - side]);
    ax.push_back((v1.x - v0.x) / dt);
    ay.push_back((v1.y - v0.y) / dt);
  }
  if (ax.size() < 3) return {0, 0};
  return {median(ax), median(ay)};
}

// The search with lines through `side` frames on each side of a split. The
// floors below which a change or a speed is noise are the options' (set for
// three frames) scaled to the side: a line's slope through s frames is
// √(s(s²−1)/24) times surer than through three, and a slow object moves
// enough over more frames.
CoarseResult search_at_side(const std::vector<cv::Point2d>& positions,
                            const std::vector<double>& t_s, const std::vector<bool>& valid,
                            const CoarseOptions& options, const int side) {
  const int n = static_cast<int>(positions.size());
  const double min_delta_px =
      options.min_delta_a_px * std::sqrt(24.0 / (side * (side * side - 1.0)));
  const double min_speed_px = options.min_speed_px_per_frame * 3.0 / side;
  CoarseResult result;
  result.delta_a_px.assign(n, 0.0);
  auto all_valid = [&](int a, int b) {
    if (a < 0 || b >= n) return false;
    for (int i = a; i <= b; ++i)
      if (!valid[i]) return false;
    return true;
  };
  // δa_i: how far frame i lands from the constant-acceleration motion of the
  // three frames before it. Equals p_i − 3p_{i−1} + 3p_{i−2} − p_{i−3} at a
  // constant rate, and stays exact for variable frame rates.
  std::vector<double> defined;
  for (int i = 3; i < n; ++i) {
    if (!all_valid(i - 3, i)) continue;
    const cv::Point2d pred =
        extrapolate({t_s[i - 3], t_s[i - 2], t_s[i - 1]},
                    {positions[i - 3], positions[i - 2], positions[i - 1]}, t_s[i]);
    result.delta_a_px[i] = cv::norm(positions[i] - pred);
    defined.push_back(result.delta_a_px[i]);
  }
  int valid_count = static_cast<int>(std::count(valid.begin(), valid.end(), true));
  if (valid_count < options.min_frames_before + options.min_frames_after + 1) {
    result.reason = "the object is seen in too few frames (" + std::to_string(valid_count) + ")";
    return result;
  }

  // Mean speed per frame over runs of `side` frames.
  double max_speed = 0.0;
  for (int i = side - 1; i < n; ++i)
    if (all_valid(i - side + 1, i))
      max_speed =
          std::max(max_speed, cv::norm(positions[i] - positions[i - side + 1]) / (side - 1));
  if (max_speed < min_speed_px) {
    result.reason = "the object does not move";
    return result;
  }

  // The object's steady acceleration (gravity, seen in the image) as the
  // median second difference over frames where it moves: contacts are few,
  // so they do not move the median. The split scores below work on positions
  // with it taken out; otherwise free fall alone bends the lines at 30 fps
  // (a velocity change of g·3T over three frames) as much as a contact.
  // With longer lines (a slow object, whose second differences are mostly
  // jitter) from the change of slope between neighbouring runs of `side`
  // frames instead: jitter in the acceleration bends every long line.
  const cv::Point2d accel =
      side == 3 ? steady_acceleration(positions, t_s, valid, min_speed_px)
                : steady_acceleration_of_lines(positions, t_s, valid, side);
  const double t_mid = t_s[n / 2];
  std::vector<cv::Point2d> level(positions);
  for (int k = 0; k < n; ++k) level[k] -= 0.5 * (t_s[k] - t_mid) * (t_s[k] - t_mid) * accel;
  // The split score: how much the velocity of a line through the three frames
  // before a split differs from that of the frames after it, in px per frame.
  // It is δa summed over the split and far less sensitive to box jitter.
  auto slope = [&](int a, int b) { return line_slope(level, t_s, a, b); };
  auto split_end = [&](int j) {  // last frame after the split used by the line after it
    int b = j + 1;
    while (b < std::min(n - 1, j + side - 1) && valid[b + 1]) ++b;
    return b;
  };
  std::vector<double> change(n, 0.0);
  std::vector<double> changes, rest_changes;
  for (int j = side; j + 1 < n; ++j) {
    if (!all_valid(j - side, j + 1)) continue;
    const double period = t_s[j] - t_s[j - 1];
    // A body at rest before the split has no contact there, and levelling
    // its still frames by the flight's acceleration would bend them: a rest
    // at the end of a clip must not raise the noise level.
    if (cv::norm(line_slope(positions, t_s, j - side, j - 1)) * (t_s[j - 1] - t_s[j - side]) /
            (side - 1) <
        min_speed_px) {
      if (options.rest_noise_below > 0)
        rest_changes.push_back(cv::norm(line_slope(positions, t_s, j, split_end(j)) -
                                        line_slope(positions, t_s, j - side, j - 1)) *
                               period);
      continue;
    }
    change[j] = cv::norm(slope(j, split_end(j)) - slope(j - side, j - 1)) * period;
    changes.push_back(change[j]);
  }
  if (static_cast<int>(changes.size()) < options.rest_noise_below)
    changes.insert(changes.end(), rest_changes.begin(), rest_changes.end());
  // Splits near a contact score high, so the noise level is a low quantile.
  double noise = 0.0;
  if (!changes.empty()) {
    const size_t q = changes.size() / 4;
    std::nth_element(changes.begin(), changes.begin() + q, changes.end());
    noise = changes[q];
  }
  const double change_threshold = std::max(min_delta_px, options.noise_factor * noise);

  std::string last_reason = "no change of motion found (largest change below " +
                            std::to_string(change_threshold) + " px per frame)";
  int i = side;
  while (i < n) {
    if (!all_valid(i - side, i)) {
      ++i;
      continue;
    }
    const cv::Point2d v_in = slope(i - side, i - 1);  // on the levelled positions
    // The object's own mean speed over the frames entering the split.
    const double speed_in = cv::norm(line_slope(positions, t_s, i - side, i - 1));
    const double step_in = speed_in * (t_s[i] - t_s[i - 1]);
    if (i + 1 >= n || !valid[i + 1]) {
      // One frame after: a contact here cannot be timed, but say so.
      const cv::Point2d pred = level[i - 1] + v_in * (t_s[i] - t_s[i - 1]);
      if (cv::norm(level[i] - pred) > change_threshold && step_in >= min_speed_px)
        last_reason = "too few frames after the contact between frames " + std::to_string(i - 1) +
                      " and " + std::to_string(i) +
                      " (the object leaves the view or the clip ends)";
      ++i;
      continue;
    }
    const double c = change[i];
    const bool peak =
        c >= change_threshold && c >= change[i - 1] && (i + 1 >= n || c >= change[i + 1]);
    if (!peak || step_in < min_speed_px ||
        c < options.min_change_ratio * step_in) {
      ++i;  // smooth motion, a lift-off or the jitter of a slow object
      continue;
    }
    // Of the neighbouring splits keep the one whose sides are straightest.
    auto split_residual = [&](int j) {
      if (!all_valid(j - side, j + 1)) return std::numeric_limits<double>::infinity();
      return line_residual(level, t_s, j - side, j - 1) +
             line_residual(level, t_s, j, split_end(j));
    };
    // A passive contact sends the body off no faster than it came along the
    // impulse (restitution ≤ 1): a body that leaves a rest (the end of a long
    // soft contact, a toe-off) gains speed instead. Mean velocities over the
    // frames on each side, so gravity at low frame rates blurs but does not
    // reverse the comparison.
    auto passive_contact = [&](int j) {
      if (!all_valid(j - side, j + 1)) return true;
      double in_speed = 0, out_speed = 0;
      if (!impulse_speeds(line_slope(positions, t_s, j - side, j - 1),
                          line_slope(positions, t_s, j, split_end(j)), &in_speed, &out_speed))
        return true;
      return out_speed <= options.max_restitution * std::max(in_speed, 0.0);
    };
    int best = i;
    for (int j : {i - 1, i + 1})
      if (j >= side && j + 1 < n && split_residual(j) < split_residual(best)) best = j;
    if (best == i && (i + 2 >= n || !valid[i + 2])) {
      // Only two frames follow: if I_s still lies on the motion before, the
      // contact may come after it, with a single frame left to time it.
      const cv::Point2d pred = level[i - 1] + v_in * (t_s[i] - t_s[i - 1]);
      if (cv::norm(level[i] - pred) < 0.5 * change[i]) {
        last_reason = "too few frames after the contact near frame " + std::to_string(i) +
                      " (the object leaves the view or the clip ends)";
        i += 1;
        continue;
      }
    }
    if (!passive_contact(best)) {
      last_reason = "only a lift-off or push near frame " + std::to_string(best) +
                    " (the body leaves faster than it arrived)";
      i += 1;
      continue;
    }
    i = best;
    CollisionWindow w;
    w.frame_before = i - 1;
    w.frame_after = i;
    w.delta_a_px = change[i];
    w.speed_in_px_s = speed_in;
    w.steady_accel_px_s2 = accel;
    w.side_frames = side;
    // Rest frames: the object barely moves from one to the next.
    const double rest_step = options.rest_ratio * w.speed_in_px_s;
    int last_rest = i - 1;
    for (int j = i; j + 1 < n && valid[j + 1]; ++j) {
      if (cv::norm(positions[j + 1] - positions[j]) / (t_s[j + 1] - t_s[j]) >= rest_step) break;
      last_rest = j + 1;
    }
    if (last_rest >= i) {
      w.rests_after = true;
    } else if (all_valid(i + 1, i + 3)) {
      // A soft contact seen in I_s only: I_s lies off the motion that follows.
      const cv::Point2d back =
          extrapolate({t_s[i + 1], t_s[i + 2], t_s[i + 3]},
                      {positions[i + 1], positions[i + 2], positions[i + 3]}, t_s[i]);
      if (cv::norm(positions[i] - back) > std::max(change_threshold, 0.5 * change[i])) {
        w.rests_after = true;
        last_rest = i;
      }
    }
    result.windows.push_back(w);
    // The next contact needs clean frames after this one. A rest run is not
    // skipped: "rest" is relative to the incoming speed, so a low hop after a
    // bounce looks like rest and its landing (the settle) would be lost; real
    // rest has no change of motion to find anyway.
    i += side + (last_rest >= i ? 1 : 0);
  }
  if (result.windows.empty()) result.reason = last_reason;
  return result;
}

}  // namespace

CoarseResult find_collision_windows(const std::vector<cv::Point2d>& positions,
                                    const std::vector<double>& t_s, const std::vector<bool>& valid,
                                    const CoarseOptions& options) {
  const int n = static_cast<int>(positions.size());
  if (t_s.size() != positions.size() || valid.size() != positions.size())
    throw_input_error("find_collision_windows", "positions, times and flags differ in length");
  for (int i = 1; i < n; ++i)
    if (!(t_s[i] > t_s[i - 1]))
      throw_input_error("find_collision_windows", "frame times are not increasing");
  // Three frames a side first (the study's); an object too slow for its
  // change of motion to stand out of the noise there (a far object at a high
  // rate moves a fraction of a pixel a frame) is searched with longer lines.
  CoarseResult first;
  for (int side : options.sides) {
    if (side < 3 || (side > options.sides.front() && n < 2 * side + 2)) continue;
    CoarseResult r = search_at_side(positions, t_s, valid, options, side);
    if (first.delta_a_px.empty()) first = r;
    if (!r.windows.empty()) {
      r.delta_a_px = first.delta_a_px;
      return r;
    }
  }
  return first;
}

}  // namespace fbd::vision
