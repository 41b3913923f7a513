#pragma once
// Any monocular depth network exported to TorchScript (Depth Anything V2,
// ZoeDepth, Metric3D, UniDepth...), as a baseline against the sound's time of
// flight. The published networks differ in preprocessing and output, not in
// how they run, so those differences are options and one class runs them all:
//
//   RGB [3, H, W] ──bilinear──► [1, 3, h, w] ──(x − mean) / std──► network
//     ──first depth map of its output──► [h', w'] ──bilinear──► [H, W]
//
// The map is returned in the network's own space (metres, relative depth or
// inverse depth); aligning a relative or inverse map to metres is the caller's
// job, since it needs a reference the network does not have (which space the
// map is in is the caller's to say: vision::MonocularOutput).
#include <torch/csrc/jit/api/module.h>
#include <torch/types.h>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace fbd::models {

struct ScriptedDepthOptions {
  // The size the network is fed. 0: the frame's own size on that axis, rounded
  // to the nearest multiple_of (at least one multiple). A size given here must
  // be a multiple of multiple_of, since the network could not take it anyway.
  int64_t input_width = 0;
  int64_t input_height = 0;
  // The network's stride: 14 for ViT-based networks (the patch size), 32 for
  // most CNN encoders. 1: any size.
  int64_t multiple_of = 14;
  // Per-channel normalisation of the RGB values in [0, 1]: (x − mean) / std.
  // ImageNet's statistics, which all the networks above were trained with.
  std::array<double, 3> mean{0.485, 0.456, 0.406};
  std::array<double, 3> std{0.229, 0.224, 0.225};
  torch::Device device = torch::kCPU;
};

// The options from a command's flags: the mean and std as lists of R, G, B.
// Throws fbd::Error (input) naming `mean_flag` when either list is not three
// numbers (the sizes are checked when the network loads).
ScriptedDepthOptions scripted_depth_options(int64_t input_width, int64_t input_height,
                                            int64_t multiple_of, const std::vector<double>& mean,
                                            const std::vector<double>& std,
                                            const std::string& mean_flag);

// Not a trainable torch::nn::Module: the weights are frozen in the file, and
// the class only feeds the network and reads its answer.
class ScriptedDepthNet {
 public:
  // Loads `path` (torch.jit.script or torch.jit.trace, then .save()) and runs
  // one forward on a grey probe image at the input size (224 × 224 rounded to
  // multiple_of where a size is 0), so a file of the wrong kind fails here
  // rather than a thousand frames into a video. Throws fbd::Error (input)
  // naming the file when it is missing, empty or not TorchScript (a state dict
  // saved with torch.save is not), when the options are invalid, or when the
  // probe fails or gives no depth map.
  //
  // A depth map is a tensor [1, 1, h, w], [1, h, w] or [h, w] with h, w >= 2
  // and an aspect ratio within a factor of 2 of the input's (so neither a
  // classifier's [1, 1000] nor a ViT encoder's tokens [1, 257, 768] is one),
  // either alone or as the first tensor of a tuple or list, or in a dict under
  // "depth", "metric_depth" or "predicted_depth" (else its first tensor). It
  // must have at least one finite value.
  explicit ScriptedDepthNet(const std::string& path, const ScriptedDepthOptions& options = {});

  // rgb [3, H, W] in RGB order: float in [0, 1] or uint8 in [0, 255], on any
  // device. Returns the network's map as float [H, W] on the CPU, resized from
  // the network's resolution with bilinear interpolation (align_corners false).
  // Non-finite values of the network (NaN, ±inf: often pixels it masks out)
  // become 0 before the resize, so they blur into their neighbours rather than
  // spread NaN. Throws fbd::Error (input) naming the file when the image has
  // the wrong shape or the network fails or gives no depth map.
  torch::Tensor predict(const torch::Tensor& rgb);

  // The network's input size {height, width} for a frame of frame_height × frame_width.
  std::array<int64_t, 2> input_size(int64_t frame_height, int64_t frame_width) const;
  const std::string& path() const { return path_; }
  const ScriptedDepthOptions& options() const { return options_; }

 private:
  // The network's map [h', w'] for an already resized and normalised [1, 3, h, w].
  torch::Tensor run(const torch::Tensor& input);

  std::string path_;
  ScriptedDepthOptions options_;
  torch::jit::Module module_;
};

}  // namespace fbd::models
