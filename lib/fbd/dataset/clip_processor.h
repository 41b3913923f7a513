#pragma once
// Turns one recording (a manifest row) into its collision sequences: measures
// the distance from the LiDAR scan (or takes the manifest's), runs the clip
// chain (fbd/clip: impacts, a contact prior from the distance, windows,
// masks, contact times per frame rate) and turns each window into a stored
// sequence with its crops and audio-visual pairs. Independent of the store:
// the caller writes the result.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"
#include "fbd/dataset/label_overrides.h"
#include "fbd/dataset/names.h"
#include "fbd/dataset/pairs.h"
#include "fbd/dataset/sequence.h"
#include "fbd/io/manifest.h"
#include "fbd/io/rig.h"

namespace fbd::dataset {

struct ClipReport {
  std::string clip_id;
  ClipStatus status = ClipStatus::kOk;
  std::string reason;    // why it failed
  std::string warnings;  // "; "-separated notes on a clip that was built (or failed)
  int sequences = 0;
  int onsets = 0;
  std::string distance_source;
  double distance_m = 0;
  double anchor_range_m = 0, anchor_spread_m = 0;
  double manifest_distance_m = -1;  // −1 when the manifest has none
  std::string windows;              // "t0–t1;…" seconds
  double mask_iou = -1;             // mean over sequences, when truth masks exist
  std::string material, motion;     // the manifest's, for the report's breakdowns
  std::string camera;               // intrinsics used: rig camera name or "default"
};

struct ProcessedClip {
  std::vector<Sequence> sequences;
  std::vector<std::vector<Pair>> pairs;      // per sequence
  std::vector<std::vector<float>> a_impact;  // per sequence
  ClipReport report;
};

class ClipProcessor {
 public:
  ClipProcessor(const BuildConfig& config, const io::Manifest& manifest, std::optional<io::Rig> rig,
                LabelOverrides labels = {}, BoxOverrides boxes = {});
  // Throws fbd::Error naming the clip's file and the reason when the clip
  // cannot be built; the caller records it and goes on with the others.
  ProcessedClip process(const io::ManifestEntry& entry, Split split) const;

 private:
  BuildConfig config_;
  BuildChoices choices_;  // the config's names, parsed once
  io::Manifest manifest_;
  std::optional<io::Rig> rig_;
  LabelOverrides labels_;
  BoxOverrides boxes_;
};

}  // namespace fbd::dataset
