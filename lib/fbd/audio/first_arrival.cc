#include "fbd/audio/first_arrival.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "fbd/audio/highpass.h"
#include "fbd/audio/lowpass.h"
#include "fbd/core/error.h"

namespace fbd::audio {
namespace {

FirstArrival coarse_only(const io::AudioTrack& track, const ImpactOnset& coarse, std::string why) {
  FirstArrival a;
  a.t_arrival_s = coarse.t_onset_s;
  a.arrival_sample = track.sample_at(coarse.t_onset_s);
  a.uncertainty_s = 0.0005;
  a.reason = std::move(why);
  return a;
}

}  // namespace

FirstArrival pick_first_arrival(const io::AudioTrack& track, const ImpactOnset& coarse,
                                double earliest_s, const FirstArrivalOptions& o) {
  if (!(o.noise_s > 0) || o.after_peak_s < 0 || !(o.signal_s > 0) || o.clear_db < 0 ||
      o.settle_s < 0 || !(o.within > 0) || o.highpass_hz < 0 || o.lowpass_hz < 0)
    throw_input_error("first arrival",
                      "noise_s, signal_s and within must be positive, the rest not negative");
  const int fs = track.sample_rate_hz;
  const int64_t n = static_cast<int64_t>(track.samples.size());
  if (fs <= 0 || n == 0) return coarse_only(track, coarse, "no audio");

  // The part examined: noise before the coarse onset, then the start of the sound.
  const double t0 = std::max(coarse.t_onset_s - o.noise_s, earliest_s);
  const int64_t begin = std::clamp<int64_t>(track.sample_at(t0), 0, n);
  const int64_t coarse_i = std::clamp<int64_t>(track.sample_at(coarse.t_onset_s), 0, n);
  const int64_t peak_end = std::clamp<int64_t>(
      track.sample_at(std::max(coarse.t_peak_s, coarse.t_onset_s) + o.after_peak_s) + 1, 0, n);
  const int64_t margin = static_cast<int64_t>(0.001 * fs);
  if (coarse_i - begin < 2 * margin)
    return coarse_only(track, coarse, "too little audio before the onset");
  if (peak_end - coarse_i < 4)
    return coarse_only(track, coarse, "the onset is at the end of the audio");

  // Filtered from a little earlier so the filters have settled by `begin`;
  // an octave band's, four periods of its lower edge at least.
  const bool band = o.lowpass_hz > 0 && o.lowpass_hz < 0.45 * fs;
  const double settle_s =
      band && o.highpass_hz > 0 ? std::max(o.settle_s, 4.0 / o.highpass_hz) : o.settle_s;
  const int64_t run_in = std::max<int64_t>(0, begin - static_cast<int64_t>(settle_s * fs));
  std::vector<float> x(track.samples.begin() + run_in, track.samples.begin() + peak_end);
  if (o.highpass_hz > 0 && o.highpass_hz < 0.45 * fs)
    x = highpass_butterworth(x, fs, o.highpass_hz);
  if (band) x = lowpass_butterworth(x, fs, o.lowpass_hz);
  x.erase(x.begin(), x.begin() + (begin - run_in));

  // Where the sound is clearly above the noise part (its power up to 1 ms
  // before the coarse onset), in 0.5 ms steps from the coarse onset.
  const int64_t noise_end = coarse_i - begin - margin;
  double noise_power = 0;
  for (int64_t i = 0; i < noise_end; ++i) noise_power += double(x[i]) * x[i];
  noise_power /= static_cast<double>(noise_end);
  const double clear_power = noise_power * std::pow(10.0, o.clear_db / 10.0);
  const int64_t step = std::max<int64_t>(1, static_cast<int64_t>(0.0005 * fs));
  const int64_t examined = static_cast<int64_t>(x.size());
  int64_t clear = examined;
  for (int64_t i = coarse_i - begin - step; i + step <= static_cast<int64_t>(x.size());
       i += step / 2) {
    double p = 0;
    for (int64_t j = i; j < i + step; ++j) p += double(x[j]) * x[j];
    if (p / static_cast<double>(step) > clear_power) {
      clear = i + step;
      break;
    }
  }
  x.resize(static_cast<size_t>(std::min<int64_t>(static_cast<int64_t>(x.size()),
                                                 clear + static_cast<int64_t>(o.signal_s * fs))));
  const int64_t m = static_cast<int64_t>(x.size());

  // AIC(k) = k·ln σ²(x[0,k)) + (m−k)·ln σ²(x[k,m)), from prefix sums of x².
  std::vector<double> energy(static_cast<size_t>(m) + 1, 0.0);
  for (int64_t i = 0; i < m; ++i)
    energy[static_cast<size_t>(i) + 1] = energy[static_cast<size_t>(i)] + double(x[i]) * x[i];
  const double tiny = 1e-30;
  const int64_t lo = 2, hi = m - 2;
  std::vector<double> aic(static_cast<size_t>(m), std::numeric_limits<double>::infinity());
  int64_t best = -1;
  for (int64_t k = lo; k <= hi; ++k) {
    const double before = energy[static_cast<size_t>(k)] / static_cast<double>(k);
    const double after = (energy[static_cast<size_t>(m)] - energy[static_cast<size_t>(k)]) /
                         static_cast<double>(m - k);
    aic[static_cast<size_t>(k)] = static_cast<double>(k) * std::log(before + tiny) +
                                  static_cast<double>(m - k) * std::log(after + tiny);
    if (best < 0 || aic[static_cast<size_t>(k)] < aic[static_cast<size_t>(best)]) best = k;
  }
  if (best < 0) return coarse_only(track, coarse, "too few samples");
  const int64_t arrival = begin + best;
  if (best <= lo + static_cast<int64_t>(0.0005 * fs))
    return coarse_only(track, coarse,
                       "no quiet part before the sound (it starts before the window)");
  if (clear == examined || best > clear)
    return coarse_only(track, coarse, "the sound never stands clear of the noise before it");

  int64_t first = best, last = best;
  const double limit = aic[static_cast<size_t>(best)] + o.within;
  while (first - 1 >= lo && aic[static_cast<size_t>(first - 1)] <= limit) --first;
  while (last + 1 <= hi && aic[static_cast<size_t>(last + 1)] <= limit) ++last;

  FirstArrival a;
  a.refined = true;
  a.arrival_sample = arrival;
  a.t_arrival_s = track.time_of_sample_s(arrival);
  a.uncertainty_s = std::max(0.5 * static_cast<double>(last - first + 1), 0.5) / fs;
  return a;
}

}  // namespace fbd::audio
