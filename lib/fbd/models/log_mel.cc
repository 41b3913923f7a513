#include "fbd/models/log_mel.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "fbd/core/error.h"

namespace fbd::models {

double hz_to_mel(double hz) {
  return 2595.0 * std::log10(1.0 + hz / 700.0);
}
double mel_to_hz(double mel) {
  return 700.0 * (std::pow(10.0, mel / 2595.0) - 1.0);
}

torch::Tensor mel_filterbank(const LogMelOptions& o) {
  const std::string what = "log-mel options";
  if (o.sample_rate_hz <= 0) throw_input_error(what, "must be positive", "sample_rate_hz");
  if (o.n_fft < 2) throw_input_error(what, "must be at least 2", "n_fft");
  if (o.n_mels < 1) throw_input_error(what, "must be at least 1", "n_mels");
  if (o.f_min_hz < 0 || o.f_min_hz >= o.f_max_hz)
    throw_input_error(what, "needs 0 <= f_min_hz < f_max_hz", "f_min_hz");
  if (o.f_max_hz > o.sample_rate_hz / 2 + 1e-9)
    throw_input_error(what, "exceeds half the sample rate", "f_max_hz");

  const int64_t n_freqs = o.n_fft / 2 + 1;
  const double bin_hz = o.sample_rate_hz / static_cast<double>(o.n_fft);
  // n_mels + 2 edges equally spaced in mel: filter m rises from edge m to its
  // centre m + 1 and falls to edge m + 2, linearly in Hz.
  const double mel_lo = hz_to_mel(o.f_min_hz), mel_hi = hz_to_mel(o.f_max_hz);
  std::vector<double> edges_hz(o.n_mels + 2);
  for (int64_t i = 0; i < o.n_mels + 2; ++i)
    edges_hz[i] = mel_to_hz(mel_lo + (mel_hi - mel_lo) * i / static_cast<double>(o.n_mels + 1));

  torch::Tensor bank = torch::zeros({o.n_mels, n_freqs}, torch::kFloat);
  auto w = bank.accessor<float, 2>();
  for (int64_t m = 0; m < o.n_mels; ++m) {
    const double lo = edges_hz[m], centre = edges_hz[m + 1], hi = edges_hz[m + 2];
    bool any = false;
    for (int64_t k = 0; k < n_freqs; ++k) {
      const double f = k * bin_hz;
      const double rise = (f - lo) / (centre - lo), fall = (hi - f) / (hi - centre);
      const double v = std::max(0.0, std::min(rise, fall));
      w[m][k] = static_cast<float>(v);
      any = any || v > 0;
    }
    if (!any)
      throw_input_error(what,
                        "mel filter " + std::to_string(m) +
                            " falls between two FFT bins; use fewer mels or a longer n_fft",
                        "n_mels");
  }
  return bank;
}

LogMelImpl::LogMelImpl(const LogMelOptions& options) : options_(options) {
  if (options.hop_samples < 1)
    throw_input_error("log-mel options", "must be at least 1", "hop_samples");
  // Periodic Hann (torch's default), the usual choice for an STFT.
  window_ = register_buffer("window", torch::hann_window(options.n_fft));
  filterbank_ = register_buffer("filterbank", mel_filterbank(options));
}

torch::Tensor LogMelImpl::forward(const torch::Tensor& audio) {
  if (audio.dim() != 2)
    throw_internal_error("log-mel", "expects audio of shape [batch, samples], got " +
                                        std::to_string(audio.dim()) + " dimensions");
  // Reflect padding of the centred frames needs more than half a window.
  if (audio.size(1) <= options_.n_fft / 2)
    throw_internal_error("log-mel", "a clip of " + std::to_string(audio.size(1)) +
                                        " samples is too short for n_fft " +
                                        std::to_string(options_.n_fft));
  const torch::Tensor spectrum =
      torch::stft(audio, options_.n_fft, options_.hop_samples, options_.n_fft, window_,
                  /*center=*/true, /*pad_mode=*/"reflect", /*normalized=*/false,
                  /*onesided=*/true, /*return_complex=*/true);  // [B, freqs, frames]
  const torch::Tensor power = spectrum.abs().square();
  const torch::Tensor mel = torch::matmul(filterbank_, power);  // [B, n_mels, frames]
  return torch::log(mel + options_.log_eps).unsqueeze(1);
}

}  // namespace fbd::models
