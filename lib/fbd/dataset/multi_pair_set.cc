#include "fbd/dataset/multi_pair_set.h"

#include <cmath>

#include "fbd/dataset/image_rows.h"
#include "fbd/dataset/multi_collision.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::dataset {
using io::Dims;
using io::H5Store;

// The multi-collision pairs of one split (docs/formats.md, /multi/<split>).
int write_multi_pairs(H5Store& store, const std::vector<SequenceRef>& refs, Split split,
                      int pair_count, const BuildConfig& c) {
  if (pair_count <= 0) return 0;
  std::vector<MultiSource> sources;
  for (size_t i = 0; i < refs.size(); ++i) {
    const SequenceRef& r = refs[i];
    if (r.split != split) continue;
    H5Store p = H5Store::open_read(r.part);
    const std::string g = schema::part_sequence(r.id);
    MultiSource m;
    m.id = r.id;
    m.sequence_index = static_cast<int>(i);
    m.split = r.split;
    m.object = r.object;
    m.material = p.attr_string(g, schema::kMaterial);
    m.t_video_s = p.read<double>(schema::in(g, schema::kTimes));
    Dims d;
    const auto crops = p.read<uint8_t>(schema::in(g, schema::kFramesCrop), &d);
    const auto masks = p.read<uint8_t>(schema::in(g, schema::kMaskCrop));
    const int side = static_cast<int>(d[1]);
    const size_t px = static_cast<size_t>(side) * side;
    for (size_t k = 0; k < d[0]; ++k) {
      m.crop.push_back(
          cv::Mat(side, side, CV_8UC3, const_cast<uint8_t*>(crops.data() + k * px * 3)).clone());
      m.crop_mask.push_back(
          cv::Mat(side, side, CV_8UC1, const_cast<uint8_t*>(masks.data() + k * px)).clone());
    }
    const auto vt = p.read<double>(schema::in(g, schema::kVideoTime));
    m.t_collision_s = vt.empty() ? p.attr_double(g, schema::kCollisionEstimate) : vt.front();
    m.audio = p.read<float>(schema::in(g, schema::kAudio));
    m.audio_rate_hz = static_cast<int>(p.attr_int(g, schema::kAudioRateAttr));
    m.audio_t0_s = p.attr_double(g, schema::kAudioStart);
    m.a_impact = r.a_impact;
    m.a_impact_t0_s = p.attr_double(g, schema::kImpactAudioStart);
    m.onsets_s = p.read<double>(schema::in(g, schema::kOnsets));
    sources.push_back(std::move(m));
  }
  MultiOptions o;
  o.seed = c.seed;
  o.pair_count = pair_count;
  vision::FlowOptions fo;
  fo.backend = parse_choices(c).flow;
  auto flow = vision::make_optical_flow(fo);
  const MultiPairSet set = synthesize_multi_pairs(sources, split, o, *flow);
  if (set.pairs.empty()) return 0;
  const std::string g = schema::multi(to_string(split));
  std::vector<cv::Mat> rgb, fl, mask;
  std::vector<float> audio;
  std::vector<uint8_t> label;
  std::vector<int32_t> kind, frame, seq, audio_seq, multi, impact;
  for (const MultiPair& mp : set.pairs) {
    rgb.push_back(mp.rgb);
    fl.push_back(mp.flow);
    mask.push_back(mp.mask);
    audio.insert(audio.end(), mp.audio.begin(), mp.audio.end());
    label.push_back(mp.label);
    kind.push_back(static_cast<int32_t>(mp.kind));
    frame.push_back(mp.frame);
    seq.push_back(mp.sequence);
    audio_seq.push_back(mp.audio_sequence);
    multi.push_back(mp.multi_sequence);
    impact.push_back(mp.impact);
  }
  const uint64_t n = set.pairs.size();
  store.write(schema::in(g, schema::kRgb), stack<uint8_t>(rgb), image_dims(rgb));
  std::vector<cv::Mat> fl_q;
  for (const auto& f : fl) fl_q.push_back(schema::quantise_flow(f));
  store.write(schema::in(g, schema::kFlow), stack<int16_t>(fl_q), image_dims(fl_q));
  store.set_attr(g, schema::kFlowScaleAttr, schema::kFlowScalePx);
  store.write(schema::in(g, schema::kMask), stack<uint8_t>(mask), image_dims(mask));
  store.write(schema::in(g, schema::kAudio), audio, {n, audio.size() / n});
  store.write(schema::in(g, schema::kLabel), label, {n});
  store.write(schema::in(g, schema::kKind), kind, {n});
  store.write(schema::in(g, schema::kFrame), frame, {n});
  store.write(schema::in(g, schema::kSequence), seq, {n});
  store.write(schema::in(g, schema::kAudioSequence), audio_seq, {n});
  store.write(schema::in(g, schema::kMultiSequence), multi, {n});
  store.write(schema::in(g, schema::kImpact), impact, {n});
  const uint64_t m = set.sequences.size();
  constexpr uint64_t kK = 3;
  std::vector<int32_t> base(m), count(m), imp_seq(m * kK, -1);
  std::vector<uint8_t> similar(m), overlapped(m * kK, 0);
  std::vector<double> t_col(m * kK, std::nan("")), t_on(m * kK, std::nan(""));
  for (size_t i = 0; i < m; ++i) {
    const MultiSequence& ms = set.sequences[i];
    base[i] = ms.base_sequence;
    count[i] = static_cast<int32_t>(ms.impacts.size());
    similar[i] = ms.similar;
    for (size_t k = 0; k < ms.impacts.size() && k < kK; ++k) {
      imp_seq[i * kK + k] = ms.impacts[k].sequence;
      t_col[i * kK + k] = ms.impacts[k].t_video_collision_s;
      t_on[i * kK + k] = ms.impacts[k].t_onset_s;
      overlapped[i * kK + k] = ms.impacts[k].overlapped;
    }
  }
  store.write(schema::in(g, schema::kSeqBase), base, {m});
  store.write(schema::in(g, schema::kSeqCollisions), count, {m});
  store.write(schema::in(g, schema::kSeqSimilar), similar, {m});
  store.write(schema::in(g, schema::kSeqImpactSequence), imp_seq, {m, kK});
  store.write(schema::in(g, schema::kSeqTCollision), t_col, {m, kK});
  store.write(schema::in(g, schema::kSeqTOnset), t_on, {m, kK});
  store.write(schema::in(g, schema::kSeqOverlapped), overlapped, {m, kK});
  store.set_attr(g, schema::kAudioRateAttr, static_cast<int64_t>(c.audio_rate_hz));
  store.set_attr(g, schema::kPairCountTargetAttr, static_cast<int64_t>(pair_count));
  return static_cast<int>(n);
}

}  // namespace fbd::dataset
