#include "fbd/train/training_store.h"

#include <cstdio>

#include "fbd/core/error.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/dataset/store_schema.h"

namespace fbd::train {

namespace fs = std::filesystem;
namespace schema = dataset::schema;

TrainingStore TrainingStore::open(const fs::path& given) {
  fs::path path = given;
  if (fs::is_directory(path)) path /= "store.h5";
  if (!fs::exists(path))
    throw_input_error(path.string(),
                      fs::is_directory(given)
                          ? "the folder holds no store.h5 (run fbd-build-dataset first)"
                          : "no such store");
  // The opener's error names the file and says why.
  io::H5Store h5 = io::H5Store::open_read(path);
  if (!h5.has_attr("/", schema::kFormatAttr) ||
      h5.attr_string("/", schema::kFormatAttr) != schema::kFormat)
    throw_input_error(path.string(), std::string("not an fbd store (no format = \"") +
                                         schema::kFormat + "\" attribute)");
  const int version = h5.has_attr("/", schema::kSchemaVersionAttr)
                          ? static_cast<int>(h5.attr_int("/", schema::kSchemaVersionAttr))
                          : 0;
  if (version != schema::kSchemaVersion)
    throw_input_error(path.string(), "schema_version " + std::to_string(version) +
                                         ", this fbd-train reads " +
                                         std::to_string(schema::kSchemaVersion) +
                                         " (rebuild it with this version's fbd-build-dataset)");

  TrainingStore store(std::move(h5), fs::absolute(path));
  const io::H5Store& s = store.h5_;
  const std::vector<std::string> ids = s.exists(schema::kSequenceIndex)
                                           ? s.read_strings(schema::kSequenceIndex)
                                           : std::vector<std::string>{};
  uint64_t hash = hash_text(
      s.has_attr("/", schema::kConfigAttr) ? s.attr_string("/", schema::kConfigAttr) : "");
  bool rate_known = false;
  for (const std::string& id : ids) {
    const std::string g = schema::sequence(id);
    if (!s.exists(g))
      throw_input_error(path.string(), "the index names sequence " + id + ", which is missing");
    SequenceInfo q;
    q.id = id;
    auto text = [&](const char* name) {
      return s.has_attr(g, name) ? s.attr_string(g, name) : std::string();
    };
    q.clip_id = text(schema::kClipId);
    q.split = text(schema::kSplit);
    q.object = text(schema::kObject);
    q.material = text(schema::kMaterial);
    q.motion = text(schema::kMotion);
    q.distance_m = s.has_attr(g, schema::kDistance) ? s.attr_double(g, schema::kDistance) : 0;
    if (!rate_known && s.has_attr(g, schema::kAudioRateAttr)) {
      store.audio_rate_hz_ = s.attr_double(g, schema::kAudioRateAttr);
      rate_known = true;
    }
    hash = mix_seed(hash, hash_text(id + "/" + q.split));
    store.sequences_.push_back(std::move(q));
  }
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(hash));
  store.provenance_ = {store.path_.string(), version, hex, static_cast<int64_t>(ids.size())};
  return store;
}

void TrainingStore::require_group(const std::string& group, const std::string& task) const {
  if (!h5_.exists(group) || h5_.children(group).empty())
    throw_input_error(path_.string(), "has no " + group + " for the " + task +
                                          " task (was it built with pairs and depth samples?)");
}

}  // namespace fbd::train
