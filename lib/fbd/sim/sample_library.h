#pragma once
// Recorded impact sounds as an alternative to synthesis. Files (WAV, FLAC,
// OGG, AIFF: whatever fbd::io::read_audio_file reads) are read as mono,
// resampled to the simulator rate, their onset found from the signal alone,
// and trimmed so the onset sits at a known index (SourceSignal::contact_index).
// For a recording the onset is the first clearly audible sample; the true
// contact may lie a little earlier (soft hits grow out of the noise).
#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/sim/impact_sound.h"
#include "fbd/sim/rng.h"

namespace fbd::sim {

struct SampleLibraryOptions {
  int sample_rate_hz = kSoundSampleRateHz;
  bool recursive = true;
  // Onset: first sample whose |x| exceeds floor + fraction * (peak - floor).
  double onset_fraction = 0.1;
  // Noise floor: this percentile of 1 ms frame peaks over the whole file.
  double noise_floor_percentile = 20.0;
  double frame_s = 0.001;
  double pre_roll_s = 0.002;    // kept before the onset (faded in)
  double max_duration_s = 2.0;  // longer files are cut (and faded out)
  double fade_s = 0.005;
  bool normalize_peak = true;  // scale each sample to peak 1.0
  double min_peak = 1e-4;      // quieter files are not usable
  size_t max_files = 0;        // 0: no limit (files taken in path order)
};

struct RecordedImpact {
  std::filesystem::path path;
  SourceSignal signal;
  double original_peak = 0;  // before normalisation
  // The |x| level (in the output's scale) that defined the onset: every
  // sample before contact_index is at or below it, the one at it is above.
  double onset_threshold = 0;
};

// Onset index of `x` by the rule in SampleLibraryOptions; x.size() if the
// signal never rises above its floor. `threshold` receives the |x| level used.
size_t find_onset_index(const std::vector<float>& x, int sample_rate_hz,
                        const SampleLibraryOptions& options = {}, double* threshold = nullptr);

class SampleLibrary {
 public:
  // Loads every readable audio file under `folder`. Unreadable files are
  // skipped with a warning. Throws fbd::Error (input) naming the folder when
  // it cannot be read or holds no usable file.
  static SampleLibrary load(const std::filesystem::path& folder,
                            const SampleLibraryOptions& options = {});

  // Prepares one buffer (any rate) the same way load does. Throws fbd::Error
  // (input) naming `name` when it is silent or empty.
  static RecordedImpact prepare(const std::vector<float>& samples, int sample_rate_hz,
                                const std::string& name, const SampleLibraryOptions& options = {});

  size_t size() const { return impacts_.size(); }
  const RecordedImpact& at(size_t i) const { return impacts_.at(i); }
  const std::vector<RecordedImpact>& impacts() const { return impacts_; }
  // A uniformly drawn sample.
  const RecordedImpact& pick(Rng& rng) const;

 private:
  std::vector<RecordedImpact> impacts_;
};

}  // namespace fbd::sim
