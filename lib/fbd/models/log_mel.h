#pragma once
// Log-mel spectrogram of raw audio, the audio encoder's input image. The mel
// scale is HTK's, mel = 2595 log10(1 + f / 700), with triangular filters of
// peak 1 and no area normalisation (torchaudio's defaults), so a tone between
// two filter centres splits its power between them and the filters sum to one
// across the covered band.
#include <torch/nn.h>

#include <cstdint>

namespace fbd::models {

struct LogMelOptions {
  double sample_rate_hz = 48000;  // the study's recordings
  int64_t n_fft = 1024;           // 21.3 ms Hann window at 48 kHz
  int64_t hop_samples = 240;      // 5 ms: a 66.7 ms impact clip gives 14 frames
  int64_t n_mels = 64;
  double f_min_hz = 0;
  double f_max_hz = 24000;  // Nyquist at 48 kHz
  double log_eps = 1e-6;    // floor under the power so silence stays finite
};

double hz_to_mel(double hz);
double mel_to_hz(double mel);

// The filters on the one-sided STFT bins: [n_mels, n_fft / 2 + 1], float.
// Throws fbd::Error (input) for options that leave a filter without a bin.
torch::Tensor mel_filterbank(const LogMelOptions& options);

struct LogMelImpl : torch::nn::Module {
  explicit LogMelImpl(const LogMelOptions& options = {});
  // [B, samples] -> [B, 1, n_mels, frames], frames = 1 + samples / hop
  // (centred frames, reflect-padded ends); log(log_eps + |STFT|^2).
  torch::Tensor forward(const torch::Tensor& audio);
  int64_t frames(int64_t samples) const { return 1 + samples / options_.hop_samples; }
  const LogMelOptions& options() const { return options_; }
  const torch::Tensor& filterbank() const { return filterbank_; }

 private:
  LogMelOptions options_;
  torch::Tensor window_;      // buffer: follows the module to a device
  torch::Tensor filterbank_;  // buffer: [n_mels, n_fft / 2 + 1]
};
TORCH_MODULE(LogMel);

}  // namespace fbd::models
