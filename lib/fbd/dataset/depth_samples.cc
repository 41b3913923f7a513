#include "fbd/dataset/depth_samples.h"

#include <cmath>

#include "fbd/clip/depth_clip.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::dataset {

DepthSamples depth_samples_of(const io::H5Store& p, const std::string& src, int32_t sequence_index,
                              VideoTimeSource source, const BuildConfig& c) {
  DepthSamples out;
  const auto vt_fps = p.read<int32_t>(src + "/" + schema::kVideoTimeFps);
  const auto vt = p.read<double>(src + "/" + schema::kVideoTime);
  if (vt.empty()) return out;
  const auto seq_audio = p.read<float>(src + "/" + schema::kAudio);
  const double t0 = p.attr_double(src, schema::kAudioStart);
  const int rate = static_cast<int>(p.attr_int(src, schema::kAudioRateAttr));
  const float distance_m = static_cast<float>(p.attr_double(src, schema::kDistance));
  out.clip_samples = static_cast<uint64_t>(std::llround(c.depth_clip_s * rate));
  for (size_t k = 0; k < vt.size(); ++k) {
    const clip::DepthClip dc =
        clip::cut_depth_clip(seq_audio, t0, rate, vt[k], c.depth_clip_s, c.depth_lead_s);
    out.audio.insert(out.audio.end(), dc.samples.begin(), dc.samples.end());
    out.video_sample.push_back(dc.contact_sample);
    out.fps.push_back(vt_fps[k]);
    out.sequence.push_back(sequence_index);
    out.distance_m.push_back(distance_m);
    out.oracle_video_time.push_back(source == VideoTimeSource::kOracle ? 1 : 0);
  }
  return out;
}

void append_depth_samples(io::H5Store& store, Split split, const DepthSamples& d) {
  if (d.size() == 0) return;
  const std::string g = schema::depth(to_string(split));
  const uint64_t n = d.size();
  store.append(schema::in(g, schema::kAudio), d.audio, {n, d.clip_samples});
  store.append(schema::in(g, schema::kVideoSample), d.video_sample, {n});
  store.append(schema::in(g, schema::kDepthFps), d.fps, {n});
  store.append(schema::in(g, schema::kSequence), d.sequence, {n});
  store.append(schema::in(g, schema::kDistance), d.distance_m, {n});
  store.append(schema::in(g, schema::kOracleVideoTime), d.oracle_video_time, {n});
}

}  // namespace fbd::dataset
