#include "fbd/eval/test_set.h"

#include "fbd/core/error.h"
#include "fbd/dataset/chain_settings.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::eval {

std::vector<std::vector<const StoreSequence*>> StoreRecordings::test_clips() const {
  std::vector<std::vector<const StoreSequence*>> out;
  std::map<std::string, size_t> index;
  for (const StoreSequence& s : sequences) {
    if (s.split != "test") continue;
    auto [it, added] = index.emplace(s.clip_id, out.size());
    if (added) out.emplace_back();
    out[it->second].push_back(&s);
  }
  return out;
}

StoreRecordings read_store_recordings(const std::filesystem::path& store) {
  const train::TrainingStore ts = train::TrainingStore::open(store);
  const io::H5Store& h5 = ts.h5();
  const std::string subject = ts.path().string();
  StoreRecordings out;
  out.store_file = ts.path();
  out.provenance = ts.provenance();
  if (!h5.has_attr("/", dataset::schema::kConfigAttr))
    throw_input_error(subject, "has no build settings (attribute 'config')");
  out.build =
      dataset::read_build_config(h5.attr_string("/", dataset::schema::kConfigAttr), subject);
  auto text = [&](const std::string& g, const char* name) {
    return h5.has_attr(g, name) ? h5.attr_string(g, name) : std::string();
  };
  for (const train::SequenceInfo& q : ts.sequences()) {
    const std::string g = dataset::schema::sequence(q.id);
    StoreSequence s;
    s.id = q.id;
    s.clip_id = q.clip_id;
    s.split = q.split;
    s.object = q.object;
    s.material = q.material;
    s.motion = q.motion;
    s.distance_m = q.distance_m;
    s.environment = text(g, dataset::schema::kEnvironment);
    s.scene = text(g, dataset::schema::kScene);
    s.source_video = text(g, dataset::schema::kSourceVideo);
    if (s.source_video.empty() || !h5.has_attr(g, dataset::schema::kImpactAudioStart))
      throw_input_error(subject, "sequence " + q.id + " lacks source_video or a_impact_t0_s");
    s.t_onset_s = h5.attr_double(g, dataset::schema::kImpactAudioStart) + out.build.impact_lead_s;
    if (s.split == "train" && h5.exists(g + "/" + dataset::schema::kVideoTimeFps)) {
      const auto fps = h5.read<int32_t>(g + "/" + dataset::schema::kVideoTimeFps);
      const auto t = h5.read<double>(g + "/" + dataset::schema::kVideoTime);
      for (size_t i = 0; i < fps.size() && i < t.size(); ++i) s.video_time_s[fps[i]] = t[i];
    }
    out.sequences.push_back(std::move(s));
  }
  if (out.test_clips().empty()) throw_input_error(subject, "holds no test sequences");
  return out;
}

}  // namespace fbd::eval
