#pragma once
// Stage 1: the impacts a recording's audio holds, grouped into the collisions
// a sequence is built around. A property of the audio alone: no distance,
// scan or frame enters here.
#include <vector>

#include "fbd/audio/onset_detector.h"
#include "fbd/io/media.h"

namespace fbd::clip {

// Onsets closer than the group gap to the previous one: one collision window.
struct ImpactGroup {
  std::vector<audio::ImpactOnset> onsets;  // time order, never empty
  // The loudest onset in the whole band (one found in an octave band alone
  // only where the group has no other): the window centres on it.
  const audio::ImpactOnset& key() const;
  double t_onset_s() const { return key().t_onset_s; }
};

struct ImpactOptions {
  audio::OnsetOptions onset;
  double group_gap_s = 0.3;    // onsets closer than this share one group
  int max_groups = 3;          // the loudest groups are kept
  double keep_within_db = 12;  // onsets this much quieter than the loudest are other sounds
};

struct Impacts {
  double highpass_hz = 0;                  // the detector's cutoff for this recording
  std::vector<audio::ImpactOnset> onsets;  // every candidate (quiet clips avoid all of them)
  std::vector<ImpactGroup> groups;         // time order
};

// Groups given onsets (detected or hand-labelled): keeps those within
// keep_within_db of the loudest, groups them, keeps the loudest max_groups.
std::vector<ImpactGroup> group_impacts(std::vector<audio::ImpactOnset> onsets,
                                       const ImpactOptions& options = {});

// Detects the onsets in `track` and groups them.
Impacts find_impacts(const io::AudioTrack& track, const ImpactOptions& options = {});

}  // namespace fbd::clip
