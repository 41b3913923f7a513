#pragma once
// Ground truth of a simulated clip (truth/<id>.json): what the real world
// never tells a user. Documented in docs/formats.md.
#include <array>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/io/manifest.h"

namespace fbd::io {

struct TruthEvent {
  int body = 0;               // 0 is the main object; more in multi-collision clips
  std::string kind;           // bounce, settle, heel_strike, hammer_strike
  double t_contact_s = 0;     // first touch, on the video timeline
  double t_audio_arrival_s = 0;  // direct sound arrival on the audio track's timeline
  double distance_m = 0;      // microphone to contact point
  double impact_speed_mps = 0;
  std::array<double, 3> position_m{};  // camera frame: x right, y down, z forward
  bool audible = false;       // a sound was synthesized for it
  std::string sound;          // "synth:<material>", "sample:<file>", "footstep", "hammer"
};

struct DistractorSound {
  std::string kind;  // footstep or impact, off screen
  double t_audio_arrival_s = 0;
  double distance_m = 0;
};

struct TruthFrame {
  double t_s = 0;
  std::array<int, 4> bbox{};  // x, y, width, height of the sound-making bodies; zeros when out of view
  bool visible = false;
};

struct ClipTruth {
  int schema_version = 1;
  ManifestEntry entry;  // what the manifest row says
  double fps = 0;
  int width = 0, height = 0;
  double zoom = 1, pitch_deg = 0, readout_s = 0, exposure_s = 0;
  double shake_px = 0;   // handheld shake amplitude (camera.shake_px, written when > 0)
  bool clutter = false;  // cluttered, strongly textured background (scene.clutter, when true)
  double temperature_c = 20, speed_of_sound_mps = 343;
  double av_offset_s = 0;  // audio track later than the video by this
  double snr_db = 0;
  double distance_m = 0;   // microphone to the first contact of body 0
  double anchor_range_m = 0;  // camera centre to the anchor's centre (0 without a scan)
  std::array<double, 3> anchor_center_m{};  // camera frame
  std::vector<TruthEvent> events;  // sorted by contact time
  std::vector<DistractorSound> distractor_sounds;
  std::vector<TruthFrame> frames;
  std::string mask_file;  // relative to the truth folder; empty when masks are off
};

void write_truth(const std::filesystem::path& path, const ClipTruth& truth);
// Throws fbd::Error (input) naming the file for unreadable or malformed JSON.
ClipTruth read_truth(const std::filesystem::path& path);

}  // namespace fbd::io
