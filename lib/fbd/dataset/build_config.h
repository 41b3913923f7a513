#pragma once
// Everything fbd-build-dataset can be told. Every field is a command-line flag
// and a config key of the same name (dashes for underscores).
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/audio/onset_detector.h"
#include "fbd/vision/motion_intersection.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::dataset {

struct BuildConfig {
  std::filesystem::path manifest;
  std::filesystem::path rig;  // optional when no clip has a scan
  std::filesystem::path out;
  std::filesystem::path labels;  // optional hand labels (docs/formats.md, label overrides)
  std::filesystem::path boxes;   // optional hand-drawn object boxes (docs/formats.md)
  uint64_t seed = 1;
  double train_share = 0.8;  // by recording; the manifest's split column wins
  std::string shard = "";    // "i/N": build only clips with index % N == i

  // Sequences.
  double window_before_s = 0.15;  // around each detected collision
  double window_after_s = 0.15;
  double min_window_gap_s = 0.3;  // onsets closer than this share one sequence
  // Impact onsets: the 200 Hz high-pass as is, or lowered where the
  // recording's quiet part allows (finds soft impacts; audio/quiet_band.h).
  std::string onset_highpass = "quiet-part";
  // ... and in each octave band as well (an impact inside a louder sound's
  // ringing; audio/band_onsets.h).
  bool onset_bands = true;
  int full_width = 256;  // full-frame downscale width (height keeps the aspect)
  int crop_size = 128;   // square crop around the moving region
  std::vector<int> fps_variants = {240, 120, 60, 30};
  int audio_rate_hz = 48000;

  // Pairs and depth samples.
  int pairs_per_sequence = 20;        // valid pairs; as many invalid ones
  double multi_pair_share = 0.25;     // multi-collision pairs per single pair (the study: ~¼)
  double impact_clip_s = 2.0 / 30.0;  // A_impact: two 30 fps frame periods
  double impact_lead_s = 0.010;       // of A_impact before the onset
  double depth_clip_s = 0.25;         // audio per depth sample
  double depth_lead_s = 0.02;         // of the depth clip before the video collision time
  bool oracle_video_time = false;     // take video times from truth/<id>.json (simulated data)
  std::string flow = "dis";           // optical flow backend for pairs and events
  std::string event_track =
      "auto";  // video events: auto, centroid or flow (vision/motion_intersection.h)
  std::string event_fit = "auto";  // video events: auto, shared, linear or quadratic
  // Low rates see few frames in the sequence window (±0.15 s holds 9 at
  // 30 fps); a variant with fewer than this many frames on a side of the
  // contact estimate searches a window that holds them. 0 keeps the
  // sequence window.
  int event_side_frames = 8;
  // A video event farther than this from the collision time the sound and
  // the distance give is another motion (20 ms: about 7 m of depth).
  double event_max_offset_s = 0.02;
  // B-frames interpolated across a contact are left out of its timing where
  // their references lie at most this far apart (0: never;
  // vision/reference_span.h).
  double event_interpolated_span_s = 0.04;

  // LiDAR.
  double hfov_deg = 67.0;  // phone camera FOV when the rig does not describe a clip
  double max_distance_disagreement_m = 0.5;  // manifest vs LiDAR: warn above this

  bool keep_going = false;  // exit 0 even when some clips failed
  bool keep_parts = false;  // keep parts/ after a successful assembly (a rerun then skips clips)
};

template <typename Visitor>
void visit_build_fields(Visitor&& v) {
  v("manifest", &BuildConfig::manifest, "Manifest CSV of the recordings (docs/formats.md)");
  v("rig", &BuildConfig::rig,
    "rig.toml (intrinsics, LiDAR extrinsic); needed when clips have scans");
  v("out", &BuildConfig::out, "Output folder (store.h5, report.md, report.csv, events.csv)");
  v("labels", &BuildConfig::labels,
    "CSV of hand labels (clip_id, t_onset_s[, t_video_s]) replacing automatic ones");
  v("boxes", &BuildConfig::boxes,
    "CSV of hand-drawn object boxes (clip_id, t_video_s, x, y, width, height) for the masks");
  v("seed", &BuildConfig::seed, "Seed for splits and pair sampling");
  v("train_share", &BuildConfig::train_share, "Share of recordings in the training split");
  v("shard", &BuildConfig::shard, "Build one shard i/N of the clips (join shards with 'merge')");
  v("window_before_s", &BuildConfig::window_before_s, "Sequence start before each collision");
  v("window_after_s", &BuildConfig::window_after_s, "Sequence end after each collision");
  v("min_window_gap_s", &BuildConfig::min_window_gap_s,
    "Collisions closer than this share a sequence");
  v("onset_highpass", &BuildConfig::onset_highpass,
    "Impact onset high-pass: fixed (200 Hz) or quiet-part (lowered where the recording's quiet "
    "part has little low-frequency noise: finds soft impacts and heel strikes)");
  v("onset_bands", &BuildConfig::onset_bands,
    "Also find impact onsets in each octave band: an impact inside a louder sound's ringing, "
    "or rising in a band the rest of the sound hides");
  v("full_width", &BuildConfig::full_width, "Width of the full-frame downscale");
  v("crop_size", &BuildConfig::crop_size, "Side of the square crop around the moving object");
  v("fps_variants", &BuildConfig::fps_variants, "Frame rates derived by decimation");
  v("audio_rate_hz", &BuildConfig::audio_rate_hz, "Audio sample rate in the store");
  v("pairs_per_sequence", &BuildConfig::pairs_per_sequence,
    "Valid audio-visual pairs per sequence (as many invalid)");
  v("multi_pair_share", &BuildConfig::multi_pair_share,
    "Multi-collision pairs per single-collision pair");
  v("impact_clip_s", &BuildConfig::impact_clip_s, "Length of the impact clip A_impact");
  v("impact_lead_s", &BuildConfig::impact_lead_s, "Part of A_impact before the sound onset");
  v("depth_clip_s", &BuildConfig::depth_clip_s, "Audio length of a depth sample");
  v("depth_lead_s", &BuildConfig::depth_lead_s,
    "Part of the depth clip before the video collision time");
  v("oracle_video_time", &BuildConfig::oracle_video_time,
    "Take video collision times from truth files (marked as oracle)");
  v("flow", &BuildConfig::flow, "Optical flow backend");
  v("event_track", &BuildConfig::event_track,
    "What the video event stage follows: auto (flow; the mask centroid when the object moves more "
    "than half its size), centroid or flow");
  v("event_fit", &BuildConfig::event_fit,
    "Motion model on each side of a contact: auto (shared for centroids, linear for flow), shared "
    "(one acceleration), linear or quadratic");
  v("event_side_frames", &BuildConfig::event_side_frames,
    "Frames of each rate the video event search sees on each side of a collision at least "
    "(widens the window at low rates; 0: the sequence window)");
  v("event_max_offset_s", &BuildConfig::event_max_offset_s,
    "Ignore video events farther than this from the collision time given by the sound and the "
    "distance");
  v("event_interpolated_span_s", &BuildConfig::event_interpolated_span_s,
    "Leave the B-frames the encoder interpolated across a contact out of its timing where their "
    "references lie at most this far apart (0: keep them)");
  v("hfov_deg", &BuildConfig::hfov_deg,
    "Camera field of view used when the rig does not describe a clip");
  v("max_distance_disagreement_m", &BuildConfig::max_distance_disagreement_m,
    "Warn when manifest and LiDAR distances differ by more");
  v("keep_going", &BuildConfig::keep_going, "Exit 0 even when some clips failed");
  v("keep_parts", &BuildConfig::keep_parts,
    "Keep the per-clip part files after the store is assembled (a rerun then skips built clips)");
}

// Throws fbd::Error (input) naming the field for impossible values.
void validate(const BuildConfig& config);

// The options that are names, parsed into enums in this one place.
struct BuildChoices {
  vision::FlowBackend flow = vision::FlowBackend::kDis;
  vision::TrackSource event_track = vision::TrackSource::kAuto;
  vision::FitModel event_fit = vision::FitModel::kAuto;
  audio::HighpassChoice onset_highpass = audio::HighpassChoice::kFromQuietPart;
};
// Throws fbd::Error (input) naming the option and its valid names.
BuildChoices parse_choices(const BuildConfig& config);
// "i/N" → (i, N); "" → (0, 1).
std::pair<int, int> parse_shard(const std::string& shard);

}  // namespace fbd::dataset
