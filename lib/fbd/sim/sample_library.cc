#include "fbd/sim/sample_library.h"

#include <algorithm>
#include <cctype>
#include <cmath>

#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/math_constants.h"
#include "fbd/io/audio_file.h"

namespace fbd::sim {
namespace fs = std::filesystem;
namespace {

bool is_audio_file(const fs::path& p) {
  std::string ext = p.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".wav" || ext == ".flac" || ext == ".ogg" || ext == ".oga" || ext == ".aif" ||
         ext == ".aiff";
}

std::vector<fs::path> list_audio_files(const fs::path& folder, bool recursive) {
  std::error_code ec;
  if (!fs::exists(folder, ec)) throw_input_error(folder.string(), "no such folder");
  if (!fs::is_directory(folder, ec)) throw_input_error(folder.string(), "not a folder");
  std::vector<fs::path> files;
  try {
    auto visit = [&](const fs::directory_entry& e) {
      if (e.is_regular_file() && is_audio_file(e.path())) files.push_back(e.path());
    };
    if (recursive) {
      for (const auto& e : fs::recursive_directory_iterator(folder)) visit(e);
    } else {
      for (const auto& e : fs::directory_iterator(folder)) visit(e);
    }
  } catch (const fs::filesystem_error& e) {
    throw_input_error(folder.string(), std::string("cannot list folder: ") + e.what());
  }
  std::sort(files.begin(), files.end());  // directory order is not stable
  return files;
}

void validate(const SampleLibraryOptions& o) {
  const char* what = "sample library options";
  if (o.sample_rate_hz <= 0) throw_input_error(what, "must be positive", "sample_rate_hz");
  if (!(o.onset_fraction > 0 && o.onset_fraction < 1))
    throw_input_error(what, "must be in (0, 1)", "onset_fraction");
  if (o.noise_floor_percentile < 0 || o.noise_floor_percentile > 100)
    throw_input_error(what, "must be in [0, 100]", "noise_floor_percentile");
  if (!(o.frame_s > 0)) throw_input_error(what, "must be positive", "frame_s");
  if (o.pre_roll_s < 0) throw_input_error(what, "must be >= 0", "pre_roll_s");
  if (!(o.max_duration_s > 0)) throw_input_error(what, "must be positive", "max_duration_s");
  if (o.fade_s < 0) throw_input_error(what, "must be >= 0", "fade_s");
}

}  // namespace

size_t find_onset_index(const std::vector<float>& x, int sample_rate_hz,
                        const SampleLibraryOptions& o, double* threshold_out) {
  if (x.empty()) return 0;
  double peak = 0;
  for (float v : x) peak = std::max(peak, static_cast<double>(std::abs(v)));
  if (peak <= 0) return x.size();
  // Frame peaks; the quiet ones (leading silence, the decayed tail) give the floor.
  const size_t frame = std::max<size_t>(1, static_cast<size_t>(o.frame_s * sample_rate_hz));
  std::vector<double> frame_peaks;
  for (size_t i = 0; i < x.size(); i += frame) {
    double p = 0;
    for (size_t j = i; j < std::min(x.size(), i + frame); ++j)
      p = std::max(p, static_cast<double>(std::abs(x[j])));
    frame_peaks.push_back(p);
  }
  const size_t k = std::min(frame_peaks.size() - 1,
                            static_cast<size_t>(o.noise_floor_percentile / 100.0 *
                                                static_cast<double>(frame_peaks.size() - 1)));
  std::nth_element(frame_peaks.begin(), frame_peaks.begin() + static_cast<long>(k),
                   frame_peaks.end());
  const double floor = std::min(frame_peaks[k], 0.5 * peak);
  const double threshold = floor + o.onset_fraction * (peak - floor);
  if (threshold_out) *threshold_out = threshold;
  for (size_t i = 0; i < x.size(); ++i)
    if (std::abs(x[i]) > threshold) return i;
  return x.size();
}

RecordedImpact SampleLibrary::prepare(const std::vector<float>& samples, int sample_rate_hz,
                                      const std::string& name, const SampleLibraryOptions& o) {
  validate(o);
  if (samples.empty()) throw_input_error(name, "no samples");
  if (sample_rate_hz <= 0) throw_input_error(name, "no sample rate");
  io::AudioBuffer in;
  in.samples = samples;
  in.sample_rate_hz = sample_rate_hz;
  const std::vector<float> x = io::resample(in, o.sample_rate_hz).samples;

  double peak = 0;
  for (float v : x) peak = std::max(peak, static_cast<double>(std::abs(v)));
  if (!(peak >= o.min_peak)) throw_input_error(name, "silent (peak below min_peak)");
  double threshold = 0;
  const size_t onset = find_onset_index(x, o.sample_rate_hz, o, &threshold);
  if (onset >= x.size()) throw_input_error(name, "no onset found");

  const double fs = o.sample_rate_hz;
  const size_t pre = static_cast<size_t>(std::lround(o.pre_roll_s * fs));
  const size_t body = static_cast<size_t>(std::lround(o.max_duration_s * fs));
  // Output index i holds input index onset - pre + i.
  const size_t available = x.size() - onset;
  const bool cut = available > body;
  const size_t n_out = pre + std::min(available, body);
  RecordedImpact r;
  r.path = name;
  r.original_peak = peak;
  r.signal.sample_rate_hz = o.sample_rate_hz;
  r.signal.contact_index = pre;
  r.signal.samples.assign(n_out, 0.0f);
  const double scale = o.normalize_peak ? 1.0 / peak : 1.0;
  r.onset_threshold = threshold * scale;
  for (size_t i = 0; i < n_out; ++i) {
    const long long src =
        static_cast<long long>(onset) - static_cast<long long>(pre) + static_cast<long long>(i);
    if (src < 0) continue;
    double v = x[static_cast<size_t>(src)] * scale;
    // Raised-cosine fade over the pre-roll hides the cut edge.
    if (i < pre) v *= 0.5 - 0.5 * std::cos(kPi * static_cast<double>(i) / pre);
    r.signal.samples[i] = static_cast<float>(v);
  }
  if (cut) {
    const size_t fade = std::min(n_out - pre, static_cast<size_t>(o.fade_s * fs));
    for (size_t j = 0; j < fade; ++j)
      r.signal.samples[n_out - 1 - j] *= static_cast<float>(static_cast<double>(j) / fade);
  }
  return r;
}

SampleLibrary SampleLibrary::load(const fs::path& folder, const SampleLibraryOptions& o) {
  validate(o);
  const std::vector<fs::path> files = list_audio_files(folder, o.recursive);
  SampleLibrary lib;
  size_t skipped = 0;
  for (const fs::path& file : files) {
    if (o.max_files > 0 && lib.impacts_.size() >= o.max_files) break;
    try {
      const io::AudioBuffer audio = io::read_audio_file(file);
      RecordedImpact r = prepare(audio.samples, audio.sample_rate_hz, file.string(), o);
      r.path = file;
      lib.impacts_.push_back(std::move(r));
    } catch (const Error& e) {
      ++skipped;
      log::warn("skipping impact sample ", file.string(), ": ", e.reason());
    }
  }
  if (lib.impacts_.empty())
    throw_input_error(folder.string(), files.empty()
                                           ? "no audio files (wav, flac, ogg, aiff)"
                                           : "no usable audio file (" + std::to_string(skipped) +
                                                 " unreadable or silent)");
  log::debug("loaded ", lib.impacts_.size(), " impact samples from ", folder.string());
  return lib;
}

const RecordedImpact& SampleLibrary::pick(Rng& rng) const {
  if (impacts_.empty()) throw_internal_error("sample library", "empty");
  std::uniform_int_distribution<size_t> d(0, impacts_.size() - 1);
  return impacts_[d(rng)];
}

}  // namespace fbd::sim
