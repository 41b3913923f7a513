#include "fbd/clip/impacts.h"

#include <algorithm>

namespace fbd::clip {

namespace {

// Quieter than: an onset found in one octave band alone is loud over that
// band's floor, a scale the whole band's onsets are not on, so any
// whole-band onset outranks it.
bool quieter(const audio::ImpactOnset& a, const audio::ImpactOnset& b) {
  const bool a_band = a.band_high_hz > 0, b_band = b.band_high_hz > 0;
  if (a_band != b_band) return a_band;
  return a.strength_db < b.strength_db;
}

}  // namespace

const audio::ImpactOnset& ImpactGroup::key() const {
  return *std::max_element(onsets.begin(), onsets.end(), quieter);
}

std::vector<ImpactGroup> group_impacts(std::vector<audio::ImpactOnset> onsets,
                                       const ImpactOptions& options) {
  std::vector<ImpactGroup> groups;
  if (onsets.empty()) return groups;
  // Measured against the loudest on the same scale (see quieter()).
  const double strongest = std::max_element(onsets.begin(), onsets.end(), quieter)->strength_db;
  onsets.erase(std::remove_if(onsets.begin(), onsets.end(),
                              [&](const auto& o) {
                                return o.strength_db < strongest - options.keep_within_db;
                              }),
               onsets.end());
  std::sort(onsets.begin(), onsets.end(),
            [](const auto& a, const auto& b) { return a.t_onset_s < b.t_onset_s; });
  for (const auto& o : onsets) {
    if (!groups.empty() &&
        o.t_onset_s - groups.back().onsets.back().t_onset_s < options.group_gap_s)
      groups.back().onsets.push_back(o);
    else
      groups.push_back({{o}});
  }
  // Loudest groups first, at most max_groups, then back in time order.
  std::stable_sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
    return a.onsets.front().strength_db > b.onsets.front().strength_db;
  });
  if (static_cast<int>(groups.size()) > options.max_groups)
    groups.resize(static_cast<size_t>(std::max(options.max_groups, 0)));
  std::sort(groups.begin(), groups.end(), [](const auto& a, const auto& b) {
    return a.onsets.front().t_onset_s < b.onsets.front().t_onset_s;
  });
  return groups;
}

Impacts find_impacts(const io::AudioTrack& track, const ImpactOptions& options) {
  Impacts out;
  // Chosen once, so the choice is recorded and not made twice.
  out.highpass_hz = audio::chosen_highpass_hz(track.samples, track.sample_rate_hz, options.onset);
  out.onsets = audio::detect_impact_onsets_below(track.samples, track.sample_rate_hz,
                                                 track.t_start_s, options.onset, out.highpass_hz);
  out.groups = group_impacts(out.onsets, options);
  return out;
}

}  // namespace fbd::clip
