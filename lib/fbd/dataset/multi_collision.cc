#include "fbd/dataset/multi_collision.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <opencv2/imgproc.hpp>

#include "fbd/audio/impact_clip.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/core/time_base.h"

namespace fbd::dataset {
namespace {

int sequence_of(const std::vector<MultiSource>& sources, int i) {
  const int s = sources[static_cast<size_t>(i)].sequence_index;
  return s >= 0 ? s : i;
}

void check_source(const MultiSource& s) {
  const std::string what = "multi-collision source " + s.id;
  if (s.crop.empty()) throw_input_error(what, "has no frames");
  if (s.crop.size() != s.crop_mask.size() || s.crop.size() != s.t_video_s.size())
    throw_input_error(what, "frames, masks and frame times differ in count");
  const cv::Size c = s.crop.front().size();
  for (size_t k = 0; k < s.crop.size(); ++k) {
    if (s.crop[k].size() != c || s.crop[k].type() != CV_8UC3)
      throw_input_error(what, "crop " + std::to_string(k) +
                                  " is not an 8-bit 3-channel image of the first crop's size");
    if (s.crop_mask[k].size() != c || s.crop_mask[k].type() != CV_8UC1)
      throw_input_error(what,
                        "mask " + std::to_string(k) + " is not an 8-bit mask of the crop's size");
  }
  if (s.audio_rate_hz <= 0) throw_input_error(what, "has no audio sample rate");
  if (s.a_impact.empty()) throw_input_error(what, "has no impact clip A_impact");
}

double collision_time_s(const MultiSource& s) {
  if (std::isfinite(s.t_collision_s)) return s.t_collision_s;
  if (s.collision_frame >= 0 && s.collision_frame < static_cast<int>(s.t_video_s.size()))
    return s.t_video_s[static_cast<size_t>(s.collision_frame)];
  throw_input_error("multi-collision source " + s.id,
                    "has neither a video collision time nor a collision frame");
}

int nearest(const std::vector<double>& t, double t_s) {
  return static_cast<int>(FrameTimeline(t).nearest_frame(t_s));
}

double half_period_s(const std::vector<double>& t) {
  return t.size() > 1 ? 0.5 * FrameTimeline(t).median_period_s() : 1e9;
}

// The onset an impact clip was cut around: the first one inside it.
double clip_onset_s(const MultiSource& s) {
  const double t1 = s.a_impact_t0_s + static_cast<double>(s.a_impact.size()) / s.audio_rate_hz;
  for (double o : s.onsets_s)
    if (o >= s.a_impact_t0_s && o < t1) return o;
  return s.a_impact_t0_s;
}

int64_t sample_of(double t_s, double t0_s, int rate_hz) {
  return std::llround((t_s - t0_s) * rate_hz);
}

// Integer translation with zero fill; exact, so pasted pixels equal the donor's.
cv::Mat translate(const cv::Mat& src, cv::Point off) {
  cv::Mat out = cv::Mat::zeros(src.size(), src.type());
  const cv::Rect frame({0, 0}, src.size());
  const cv::Rect dst = frame & (frame + off);
  if (dst.area() > 0) src(dst - off).copyTo(out(dst));
  return out;
}

// Donor frame shown at base time t_base_s, or −1 outside the donor's
// collision neighbourhood or between its frames.
int donor_frame(const MultiSource& d, double t_collision_s, double shift_s, double t_base_s,
                double half_period, double span_s) {
  const double tau = t_base_s - shift_s;
  const int j = nearest(d.t_video_s, tau);
  const double tj = d.t_video_s[static_cast<size_t>(j)];
  if (std::abs(tj - tau) > half_period + 1e-9) return -1;
  if (std::abs(tj - t_collision_s) > span_s + 1e-9) return -1;
  return j;
}

std::vector<float> slice(const std::vector<float>& a, int64_t first, size_t len) {
  std::vector<float> out(len, 0.0f);
  for (size_t n = 0; n < len; ++n) {
    const int64_t i = first + static_cast<int64_t>(n);
    if (i >= 0 && i < static_cast<int64_t>(a.size())) out[n] = a[static_cast<size_t>(i)];
  }
  return out;
}

bool intervals_overlap(int64_t a0, int64_t a1, int64_t b0, int64_t b1) {
  return a0 < b1 && b0 < a1;
}

}  // namespace

std::vector<int> donor_candidates(const std::vector<MultiSource>& sources, int base,
                                  const std::vector<int>& already, DonorLook look) {
  const MultiSource& b = sources.at(static_cast<size_t>(base));
  std::vector<int> out;
  for (int j = 0; j < static_cast<int>(sources.size()); ++j) {
    const MultiSource& d = sources[static_cast<size_t>(j)];
    if (j == base || d.split != b.split) continue;
    if (std::find(already.begin(), already.end(), j) != already.end()) continue;
    bool ok;
    if (look == DonorLook::kSimilar) {
      ok = d.object == b.object || d.material == b.material;
    } else {
      ok = d.object != b.object;
      for (int a : already) ok = ok && d.object != sources[static_cast<size_t>(a)].object;
    }
    if (ok) out.push_back(j);
  }
  return out;
}

MultiSequence compose_multi_sequence(const std::vector<MultiSource>& sources, int base,
                                     const std::vector<int>& donors,
                                     const std::vector<int>& patch_frames,
                                     const std::vector<cv::Point>& offsets, const MultiOptions& o) {
  if (base < 0 || base >= static_cast<int>(sources.size()))
    throw_input_error("compose_multi_sequence", "base index out of range", "base");
  if (patch_frames.size() != donors.size() || offsets.size() != donors.size())
    throw_input_error("compose_multi_sequence", "need one patch frame and one offset per donor");
  const MultiSource& b = sources[static_cast<size_t>(base)];
  check_source(b);
  const size_t n_frames = b.crop.size();
  const int rate = b.audio_rate_hz;

  MultiSequence m;
  m.base_source = base;
  m.base_sequence = sequence_of(sources, base);
  m.split = b.split;
  m.t_video_s = b.t_video_s;
  m.audio = b.audio;
  m.audio_rate_hz = rate;
  m.audio_t0_s = b.audio_t0_s;
  for (const auto& c : b.crop) m.crop.push_back(c.clone());
  m.object_mask.emplace_back();
  for (const auto& k : b.crop_mask) m.object_mask.back().push_back(k != 0);
  for (auto& k : m.object_mask.back()) k /= 255;

  MultiImpact own;
  own.source = base;
  own.sequence = m.base_sequence;
  own.object = b.object;
  own.material = b.material;
  own.t_video_collision_s = collision_time_s(b);
  own.collision_frame = nearest(b.t_video_s, own.t_video_collision_s);
  own.t_onset_s = clip_onset_s(b);
  own.a_impact_t0_s = b.a_impact_t0_s;
  own.a_impact_first_sample = sample_of(b.a_impact_t0_s, b.audio_t0_s, rate);
  m.impacts.push_back(own);
  std::vector<std::pair<int64_t, int64_t>> clips{
      {own.a_impact_first_sample,
       own.a_impact_first_sample + static_cast<int64_t>(b.a_impact.size())}};

  for (size_t d = 0; d < donors.size(); ++d) {
    if (donors[d] < 0 || donors[d] >= static_cast<int>(sources.size()) || donors[d] == base)
      throw_input_error("compose_multi_sequence", "donor index out of range or the base itself",
                        "donors");
    const MultiSource& s = sources[static_cast<size_t>(donors[d])];
    check_source(s);
    const std::string what = "multi-collision donor " + s.id;
    if (s.split != b.split)
      throw_input_error(what, "is in split " + to_string(s.split) + ", the base " + b.id + " in " +
                                  to_string(b.split));
    if (s.crop.front().size() != b.crop.front().size())
      throw_input_error(what, "crop size differs from the base " + b.id);
    if (s.audio_rate_hz != rate)
      throw_input_error(what, "audio rate differs from the base " + b.id);
    const int kp = patch_frames[d];
    if (kp < 0 || kp >= static_cast<int>(n_frames))
      throw_input_error(what, "patch frame outside the base's frames");

    const double tc = collision_time_s(s);
    const int jc = nearest(s.t_video_s, tc);
    const double shift =
        b.t_video_s[static_cast<size_t>(kp)] - s.t_video_s[static_cast<size_t>(jc)];
    const double hp = half_period_s(s.t_video_s);
    std::vector<cv::Mat> layer(n_frames);
    for (size_t k = 0; k < n_frames; ++k) {
      const int j = donor_frame(s, tc, shift, b.t_video_s[k], hp, o.patch_half_span_s);
      if (j < 0) {
        layer[k] = cv::Mat::zeros(b.crop.front().size(), CV_8UC1);
        continue;
      }
      cv::Mat mask = translate(s.crop_mask[static_cast<size_t>(j)] != 0, offsets[d]);
      translate(s.crop[static_cast<size_t>(j)], offsets[d]).copyTo(m.crop[k], mask);
      for (auto& earlier : m.object_mask) earlier[k].setTo(0, mask);
      layer[k] = mask / 255;
    }
    m.object_mask.push_back(std::move(layer));

    // Audio: the donor's clip at its own delay after the pasted collision.
    MultiImpact im;
    im.source = donors[d];
    im.sequence = sequence_of(sources, donors[d]);
    im.object = s.object;
    im.material = s.material;
    im.shift_s = shift;
    im.offset_px = offsets[d];
    im.t_video_collision_s = tc + shift;
    im.collision_frame = nearest(b.t_video_s, im.t_video_collision_s);
    im.t_onset_s = clip_onset_s(s) + shift;
    im.a_impact_t0_s = s.a_impact_t0_s + shift;
    im.a_impact_first_sample = sample_of(im.a_impact_t0_s, b.audio_t0_s, rate);
    const int64_t first = im.a_impact_first_sample;
    const int64_t end = first + static_cast<int64_t>(s.a_impact.size());
    for (const auto& [c0, c1] : clips)
      im.overlapped = im.overlapped || intervals_overlap(first, end, c0, c1);
    for (size_t n = 0; n < s.a_impact.size(); ++n) {
      const int64_t i = first + static_cast<int64_t>(n);
      if (i < 0 || i >= static_cast<int64_t>(m.audio.size())) continue;
      float& a = m.audio[static_cast<size_t>(i)];
      a = im.overlapped ? std::clamp(a + s.a_impact[n], -1.0f, 1.0f) : s.a_impact[n];
    }
    clips.emplace_back(first, end);
    m.impacts.push_back(std::move(im));
  }
  return m;
}

std::vector<MultiPair> make_multi_pairs(const std::vector<MultiSource>& sources,
                                        const MultiSequence& m, int multi_index,
                                        const MultiOptions& o, vision::OpticalFlow& flow,
                                        uint64_t seed) {
  std::vector<MultiPair> out;
  const int n_frames = static_cast<int>(m.crop.size());
  if (n_frames < 2 || m.impacts.empty()) return out;
  const MultiSource& b = sources.at(static_cast<size_t>(m.base_source));
  const size_t clip_len = b.a_impact.size();
  const cv::Size crop_size = m.crop.front().size();
  SeededDraw draw(seed);

  std::map<int, cv::Mat> flows;
  auto to_bgr = [&](int k) {
    if (o.input_is_bgr) return m.crop[static_cast<size_t>(k)];
    cv::Mat bgr;
    cv::cvtColor(m.crop[static_cast<size_t>(k)], bgr, cv::COLOR_RGB2BGR);
    return bgr;
  };
  auto make = [&](int frame, PairKind kind) {
    MultiPair p;
    p.kind = kind;
    p.frame = frame;
    p.label = kind == PairKind::kValid ? 1 : 0;
    p.multi_sequence = multi_index;
    p.sequence = m.base_sequence;
    if (o.input_is_bgr)
      cv::cvtColor(m.crop[static_cast<size_t>(frame)], p.rgb, cv::COLOR_BGR2RGB);
    else
      p.rgb = m.crop[static_cast<size_t>(frame)].clone();
    auto it = flows.find(frame);
    if (it == flows.end())
      it = flows.emplace(frame, flow.compute(to_bgr(frame), to_bgr(frame - 1))).first;
    p.flow = it->second.clone();
    p.mask = cv::Mat::zeros(crop_size, CV_8UC1);
    return p;
  };
  auto impact_audio = [&](size_t i) {
    return slice(m.audio, m.impacts[i].a_impact_first_sample, clip_len);
  };
  auto visible = [&](size_t i, int f) {
    return cv::countNonZero(m.object_mask[i][static_cast<size_t>(f)]) > 0;
  };

  // Valid: frames near each collision where its object shows, its clip, its pixels only.
  const double fps = 1.0 / std::max(1e-6, FrameTimeline(m.t_video_s).median_period_s());
  const int half_span = std::max(3, static_cast<int>(std::lround(o.valid_half_span_s * fps)));
  for (size_t i = 0; i < m.impacts.size(); ++i) {
    const int cf = m.impacts[i].collision_frame;
    std::vector<int> pool;
    for (int f = std::max(1, cf - half_span); f <= std::min(n_frames - 1, cf + half_span); ++f)
      if (visible(i, f)) pool.push_back(f);
    if (pool.empty()) continue;
    draw.shuffle(pool);
    const std::vector<float> a = impact_audio(i);
    for (int k = 0; k < o.pairs_per_impact; ++k) {
      MultiPair p = make(pool[static_cast<size_t>(k) % pool.size()], PairKind::kValid);
      m.object_mask[i][static_cast<size_t>(p.frame)].copyTo(p.mask);
      p.label = 1;
      p.audio = a;
      p.impact = static_cast<int>(i);
      p.audio_sequence = m.impacts[i].sequence;
      out.push_back(std::move(p));
    }
  }
  const int n_valid = static_cast<int>(out.size());
  if (n_valid == 0) return out;

  // Invalid, half: quiet audio of the merged sequence, away from every onset.
  std::vector<double> onsets = b.onsets_s;
  for (size_t i = 1; i < m.impacts.size(); ++i) onsets.push_back(m.impacts[i].t_onset_s);
  io::AudioTrack track;
  track.samples = m.audio;
  track.sample_rate_hz = m.audio_rate_hz;
  track.t_start_s = m.audio_t0_s;
  const double clip_s = static_cast<double>(clip_len) / m.audio_rate_hz;
  const auto quiet = audio::sample_quiet_clips(track, onsets, n_valid / 2, clip_s,
                                               o.quiet_min_gap_s, mix_seed(seed, 1));
  for (double t : quiet) {
    MultiPair p = make(draw.in_range(1, n_frames - 1), PairKind::kQuietAudio);
    p.audio = slice(m.audio, sample_of(t, m.audio_t0_s, m.audio_rate_hz), clip_len);
    p.audio_sequence = m.base_sequence;
    out.push_back(std::move(p));
  }

  // Invalid, the rest: an impact clip whose object is not in the frame. Only
  // clips that overlap no other impact, so the audio holds nothing shown.
  std::vector<std::pair<int, size_t>> absent;
  for (size_t i = 0; i < m.impacts.size(); ++i) {
    const int64_t a0 = m.impacts[i].a_impact_first_sample, a1 = a0 + static_cast<int64_t>(clip_len);
    bool alone = true;
    for (size_t j = 0; j < m.impacts.size(); ++j) {
      const int64_t b0 = m.impacts[j].a_impact_first_sample,
                    b1 = b0 + static_cast<int64_t>(clip_len);
      if (j != i && intervals_overlap(a0, a1, b0, b1)) alone = false;
    }
    if (!alone) continue;
    for (int f = 1; f < n_frames; ++f)
      if (!visible(i, f)) absent.emplace_back(f, i);
  }
  // Without such a frame: the clip of a sequence of this split showing none of these objects.
  std::vector<int> outsiders;
  if (absent.empty()) {
    for (int j = 0; j < static_cast<int>(sources.size()); ++j) {
      const MultiSource& s = sources[static_cast<size_t>(j)];
      bool shown = s.split != m.split;
      for (const auto& im : m.impacts) shown = shown || s.object == im.object || im.source == j;
      if (!shown && !s.a_impact.empty()) outsiders.push_back(j);
    }
  }
  const int n_other = n_valid - static_cast<int>(quiet.size());
  for (int k = 0; k < n_other && (!absent.empty() || !outsiders.empty()); ++k) {
    if (!absent.empty()) {
      const auto [f, i] = absent[draw.index(absent.size())];
      MultiPair p = make(f, PairKind::kOtherImpact);
      p.audio = impact_audio(i);
      p.impact = static_cast<int>(i);
      p.audio_sequence = m.impacts[i].sequence;
      out.push_back(std::move(p));
    } else {
      const int j = outsiders[draw.index(outsiders.size())];
      MultiPair p = make(draw.in_range(1, n_frames - 1), PairKind::kOtherImpact);
      p.audio = sources[static_cast<size_t>(j)].a_impact;
      p.audio.resize(clip_len, 0.0f);
      p.audio_sequence = sequence_of(sources, j);
      out.push_back(std::move(p));
    }
  }
  return out;
}

namespace {

// Base frames where a donor's collision may go: its impact clip inside the
// base audio, its collision apart from those already there.
std::vector<int> allowed_patch_frames(const MultiSource& b, const MultiSource& d,
                                      const std::vector<double>& collisions_s,
                                      const MultiOptions& o) {
  std::vector<int> out;
  const double tc = collision_time_s(d);
  const int jc = nearest(d.t_video_s, tc);
  const int64_t len = static_cast<int64_t>(d.a_impact.size());
  for (int k = 1; k + 1 < static_cast<int>(b.t_video_s.size()); ++k) {
    const double shift = b.t_video_s[static_cast<size_t>(k)] - d.t_video_s[static_cast<size_t>(jc)];
    const int64_t first = sample_of(d.a_impact_t0_s + shift, b.audio_t0_s, b.audio_rate_hz);
    if (first < 0 || first + len > static_cast<int64_t>(b.audio.size())) continue;
    bool apart = true;
    for (double t : collisions_s)
      apart = apart && std::abs(tc + shift - t) >= o.min_collision_gap_s;
    if (apart) out.push_back(k);
  }
  return out;
}

// A shift inside the crop that keeps most of the donor object in view and off
// the objects already there, over the frames it is pasted into.
cv::Point pick_offset(const MultiSequence& so_far, const MultiSource& d, int patch_frame,
                      const MultiOptions& o, SeededDraw& draw) {
  const int c = so_far.crop.front().cols;
  const int reach = static_cast<int>(std::lround(o.max_shift_fraction * c));
  const double tc = collision_time_s(d);
  const int jc = nearest(d.t_video_s, tc);
  const double shift =
      so_far.t_video_s[static_cast<size_t>(patch_frame)] - d.t_video_s[static_cast<size_t>(jc)];
  const double hp = half_period_s(d.t_video_s);
  std::vector<std::pair<int, int>> frames;  // (base, donor)
  for (size_t k = 0; k < so_far.t_video_s.size(); k += 2) {
    const int j = donor_frame(d, tc, shift, so_far.t_video_s[k], hp, o.patch_half_span_s);
    if (j >= 0) frames.emplace_back(static_cast<int>(k), j);
  }
  std::vector<cv::Mat> occupied;
  for (const auto& [k, j] : frames) {
    cv::Mat occ = cv::Mat::zeros(so_far.crop.front().size(), CV_8UC1);
    for (const auto& layer : so_far.object_mask) occ |= layer[static_cast<size_t>(k)];
    occupied.push_back(occ);
  }
  cv::Point best{0, 0};
  double best_score = -1e18;
  for (int trial = 0; trial < 9; ++trial) {
    const cv::Point off = trial == 0 || reach == 0 ? cv::Point{0, 0}
                                                   : cv::Point{draw.in_range(-reach, reach),
                                                               draw.in_range(-reach, reach)};
    double score = 0;
    for (size_t f = 0; f < frames.size(); ++f) {
      const cv::Mat mask = translate(d.crop_mask[static_cast<size_t>(frames[f].second)] != 0, off);
      score += cv::countNonZero(mask) - 3.0 * cv::countNonZero(mask & occupied[f]);
    }
    if (score > best_score) best_score = score, best = off;
  }
  return best;
}

}  // namespace

MultiPairSet synthesize_multi_pairs(const std::vector<MultiSource>& sources, Split split,
                                    const MultiOptions& o, vision::OpticalFlow& flow) {
  MultiPairSet set;
  set.split = split;
  std::vector<int> bases;
  for (int i = 0; i < static_cast<int>(sources.size()); ++i)
    if (sources[static_cast<size_t>(i)].split == split) bases.push_back(i);
  if (o.pair_count <= 0 || bases.size() < 2) return set;
  for (int i : bases) check_source(sources[static_cast<size_t>(i)]);

  SeededDraw draw(mix_seed(o.seed, hash_text("multi/" + to_string(split))));
  draw.shuffle(bases);
  const int give_up = 8 * static_cast<int>(bases.size()) + 16;
  int failures = 0;
  for (uint64_t attempt = 0;
       static_cast<int>(set.pairs.size()) < o.pair_count && failures < give_up; ++attempt) {
    const int base = bases[attempt % bases.size()];
    const MultiSource& b = sources[static_cast<size_t>(base)];
    const int collisions = draw.chance(o.three_share) ? 3 : 2;
    const bool similar = draw.chance(o.similar_share);
    const DonorLook look = similar ? DonorLook::kSimilar : DonorLook::kDifferent;

    std::vector<int> donors, patch;
    std::vector<cv::Point> offsets;
    std::vector<double> collision_times{collision_time_s(b)};
    MultiSequence m = compose_multi_sequence(sources, base, {}, {}, {}, o);
    bool ok = true;
    for (int d = 1; d < collisions && ok; ++d) {
      const auto cands = donor_candidates(sources, base, donors, look);
      if (cands.empty()) {
        ok = false;
        break;
      }
      const int donor = cands[draw.index(cands.size())];
      const MultiSource& s = sources[static_cast<size_t>(donor)];
      const auto frames = allowed_patch_frames(b, s, collision_times, o);
      if (frames.empty() || s.crop.front().size() != b.crop.front().size() ||
          s.audio_rate_hz != b.audio_rate_hz) {
        ok = false;
        break;
      }
      const int kp = frames[draw.index(frames.size())];
      offsets.push_back(pick_offset(m, s, kp, o, draw));
      donors.push_back(donor);
      patch.push_back(kp);
      m = compose_multi_sequence(sources, base, donors, patch, offsets, o);
      collision_times.push_back(m.impacts.back().t_video_collision_s);
    }
    if (!ok) {
      ++failures;
      continue;
    }
    m.similar = similar;
    const int index = static_cast<int>(set.sequences.size());
    auto pairs = make_multi_pairs(sources, m, index, o, flow, mix_seed(draw.next(), attempt));
    if (pairs.empty()) {
      ++failures;
      continue;
    }
    failures = 0;
    for (auto& p : pairs) set.pairs.push_back(std::move(p));
    if (!o.keep_sequences) {
      m.crop.clear();
      m.object_mask.clear();
      m.audio.clear();
    }
    set.sequences.push_back(std::move(m));
  }
  if (static_cast<int>(set.pairs.size()) > o.pair_count)
    set.pairs.resize(static_cast<size_t>(o.pair_count));
  if (static_cast<int>(set.pairs.size()) < o.pair_count)
    log::warn("multi-collision ", to_string(split), ": made ", set.pairs.size(), " of ",
              o.pair_count, " pairs (too few sequences that can be combined)");
  return set;
}

}  // namespace fbd::dataset
