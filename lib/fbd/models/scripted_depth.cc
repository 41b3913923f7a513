#include "fbd/models/scripted_depth.h"

#include <c10/util/Exception.h>
#include <torch/csrc/jit/serialization/import.h>
#include <torch/nn/functional/upsampling.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/core/zip_archive.h"

namespace fbd::models {
namespace {

// The probe's side where the options leave the size to the frame: ImageNet's
// 224, which every network of this kind accepts once rounded to its stride.
constexpr int64_t kProbeSidePx = 224;
// A depth map may be coarser than its input (a ViT's patches, a decoder that
// stops at half resolution) but has the same shape; a ViT encoder's tokens
// [1, 257, 768] do not.
constexpr double kMaxAspectChange = 2;
// Where a dict holds several maps, the depth is under one of these names
// (UniDepth, ZoeDepth, Hugging Face's depth models).
const char* const kDepthKeys[] = {"depth", "metric_depth", "predicted_depth"};

const char* const kExpected =
    "a depth map [1, 1, h, w], [1, h, w] or [h, w], alone or in a tuple, list or dict";

std::string shape_text(const torch::Tensor& t) {
  std::ostringstream out;
  out << t.sizes();
  return out.str();
}

// TorchScript's messages hold the script's traceback; the last line says what went wrong.
std::string last_line(const std::string& text) {
  std::istringstream in(text);
  std::string line, last;
  while (std::getline(in, line))
    if (line.find_first_not_of(" \t") != std::string::npos) last = line;
  return last.empty() ? text : last;
}

std::string torch_message(const std::exception& e) {
  if (const auto* c10 = dynamic_cast<const c10::Error*>(&e))
    return last_line(c10->what_without_backtrace());
  return last_line(e.what());
}

// What came back, in words, for the error that says it is not a depth map.
std::string describe(const c10::IValue& v, int depth = 0) {
  if (v.isTensor()) return "a tensor " + shape_text(v.toTensor());
  if (depth > 0) return v.tagKind();
  auto join = [&](const std::vector<c10::IValue>& items) {
    std::string out;
    for (const auto& item : items) out += (out.empty() ? "" : ", ") + describe(item, depth + 1);
    return out;
  };
  if (v.isTuple()) return "a tuple (" + join(v.toTupleRef().elements().vec()) + ")";
  if (v.isList()) return "a list [" + join(v.toListRef().vec()) + "]";
  if (v.isGenericDict()) {
    std::string keys;
    for (const auto& entry : v.toGenericDict())
      keys += (keys.empty() ? "" : ", ") +
              (entry.key().isString() ? entry.key().toStringRef() : entry.key().tagKind());
    return "a dict with keys (" + keys + ")";
  }
  return "a " + v.tagKind();
}

// The tensor the depth is in: the output itself, the first tensor of a tuple or
// list, or a dict's depth key. Undefined where there is none.
torch::Tensor depth_tensor(const c10::IValue& out) {
  auto first_tensor = [](const auto& items) {
    for (const c10::IValue& item : items)
      if (item.isTensor()) return item.toTensor();
    return torch::Tensor();
  };
  if (out.isTensor()) return out.toTensor();
  if (out.isTuple()) return first_tensor(out.toTupleRef().elements());
  if (out.isList()) return first_tensor(out.toListRef());
  if (out.isGenericDict()) {
    const auto dict = out.toGenericDict();
    for (const char* key : kDepthKeys)
      for (const auto& entry : dict)
        if (entry.key().isString() && entry.key().toStringRef() == key && entry.value().isTensor())
          return entry.value().toTensor();
    std::vector<c10::IValue> values;
    for (const auto& entry : dict) values.push_back(entry.value());
    return first_tensor(values);
  }
  return {};
}

// The map [h, w] when `t` is one for an input of input_h × input_w, else undefined.
torch::Tensor as_map(const torch::Tensor& t, int64_t input_h, int64_t input_w) {
  if (!t.defined()) return {};
  const auto s = t.sizes();
  const bool map_shape =
      (s.size() == 4 && s[0] == 1 && s[1] == 1) || (s.size() == 3 && s[0] == 1) || s.size() == 2;
  if (!map_shape) return {};
  const int64_t h = s[s.size() - 2], w = s[s.size() - 1];
  if (h < 2 || w < 2) return {};
  const double aspect_change =
      (static_cast<double>(h) / w) / (static_cast<double>(input_h) / input_w);
  if (aspect_change > kMaxAspectChange || aspect_change < 1 / kMaxAspectChange) return {};
  return t.reshape({h, w});
}

int64_t round_to_multiple(int64_t n, int64_t multiple) {
  const int64_t rounded = (n + multiple / 2) / multiple * multiple;
  return std::max(rounded, multiple);
}

void check_options(const std::string& path, const ScriptedDepthOptions& o) {
  if (o.multiple_of < 1) throw_input_error(path, "multiple_of must be at least 1", "multiple_of");
  for (const auto& [size, field] :
       {std::pair{o.input_width, "input_width"}, std::pair{o.input_height, "input_height"}}) {
    if (size < 0) throw_input_error(path, "must be 0 (the frame's size) or positive", field);
    if (size % o.multiple_of != 0)
      throw_input_error(path,
                        std::to_string(size) + " is not a multiple of multiple_of (" +
                            std::to_string(o.multiple_of) + ")",
                        field);
  }
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(o.mean[c])) throw_input_error(path, "must be finite", "mean");
    if (!(o.std[c] > 0) || !std::isfinite(o.std[c]))
      throw_input_error(path, "must be positive and finite", "std");
  }
}

}  // namespace

ScriptedDepthNet::ScriptedDepthNet(const std::string& path, const ScriptedDepthOptions& options)
    : path_(path), options_(options) {
  check_options(path_, options_);
  // TorchScript's own messages for these ("not a ZIP archive", "constants.pkl:
  // file not found") do not say what to do.
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::exists(path_, ec)) throw_input_error(path_, "no such file");
  if (!fs::is_regular_file(path_, ec)) throw_input_error(path_, "not a file");
  if (fs::file_size(path_, ec) == 0)
    throw_input_error(path_, "empty file, not a TorchScript network");
  verify_zip_archive(path_);  // LibTorch does not check its checksums
  try {
    module_ = torch::jit::load(path_, options_.device);
  } catch (const std::exception& e) {
    const std::string why = torch_message(e);
    if (why.find("constants.pkl") != std::string::npos)
      throw_input_error(path_,
                        "saved with torch.save (a state dict or a pickled module), not "
                        "TorchScript: export it with torch.jit.script or torch.jit.trace and "
                        "save that");
    throw_input_error(path_, "not a TorchScript network (" + why + ")");
  }
  if (!module_.find_method("forward"))
    throw_input_error(path_, "the network has no forward method");
  module_.eval();

  // Grey is the ImageNet mean, so the network sees about 0 everywhere: a value
  // no network of this kind should answer with NaN.
  const auto [h, w] = input_size(kProbeSidePx, kProbeSidePx);
  predict(torch::full({3, h, w}, 0.5f));
}

std::array<int64_t, 2> ScriptedDepthNet::input_size(int64_t frame_height,
                                                    int64_t frame_width) const {
  const int64_t m = options_.multiple_of;
  return {options_.input_height > 0 ? options_.input_height : round_to_multiple(frame_height, m),
          options_.input_width > 0 ? options_.input_width : round_to_multiple(frame_width, m)};
}

torch::Tensor ScriptedDepthNet::predict(const torch::Tensor& rgb) {
  if (!rgb.defined() || rgb.dim() != 3 || rgb.size(0) != 3 || rgb.size(1) < 1 || rgb.size(2) < 1)
    throw_input_error(path_,
                      "the image must be [3, H, W] RGB, got " +
                          (rgb.defined() ? shape_text(rgb) : std::string("no tensor")),
                      "rgb");
  if (rgb.scalar_type() != torch::kByte && !rgb.is_floating_point())
    throw_input_error(path_, "the image must be float in [0, 1] or uint8", "rgb");
  torch::NoGradGuard no_grad;
  const int64_t frame_h = rgb.size(1), frame_w = rgb.size(2);
  const auto [h, w] = input_size(frame_h, frame_w);

  torch::Tensor x = rgb.to(options_.device, torch::kFloat).unsqueeze(0);
  if (rgb.scalar_type() == torch::kByte) x = x / 255;
  namespace F = torch::nn::functional;
  const auto bilinear = [](std::vector<int64_t> size) {
    return F::InterpolateFuncOptions().size(size).mode(torch::kBilinear).align_corners(false);
  };
  if (h != frame_h || w != frame_w) x = F::interpolate(x, bilinear({h, w}));
  const auto opts = x.options();
  const auto mean = torch::tensor({options_.mean[0], options_.mean[1], options_.mean[2]}, opts);
  const auto stddev = torch::tensor({options_.std[0], options_.std[1], options_.std[2]}, opts);
  x = (x - mean.view({1, 3, 1, 1})) / stddev.view({1, 3, 1, 1});

  torch::Tensor depth = run(x);
  if (depth.size(0) != frame_h || depth.size(1) != frame_w)
    depth = F::interpolate(depth.unsqueeze(0).unsqueeze(0), bilinear({frame_h, frame_w}))[0][0];
  return depth.cpu().contiguous();
}

torch::Tensor ScriptedDepthNet::run(const torch::Tensor& input) {
  c10::IValue out;
  try {
    out = module_.forward({input});
  } catch (const std::exception& e) {
    // A traced network often takes only the size it was traced at.
    const bool size_from_frame = options_.input_width == 0 || options_.input_height == 0;
    throw_input_error(path_, "the network failed on a " + shape_text(input) +
                                 " input: " + torch_message(e) +
                                 (size_from_frame ? " (if it was exported for one input size, "
                                                    "set input_width and input_height to it)"
                                                  : ""));
  }
  torch::Tensor depth = as_map(depth_tensor(out), input.size(2), input.size(3));
  if (!depth.defined())
    throw_input_error(path_, std::string("the network is not a depth network: expected ") +
                                 kExpected + " for a " + shape_text(input) + " input, got " +
                                 describe(out));
  depth = depth.to(torch::kFloat);
  const torch::Tensor finite = torch::isfinite(depth);
  if (!finite.any().item<bool>())
    throw_input_error(path_, "the network's depth map " + shape_text(depth) +
                                 " has no finite value for a " + shape_text(input) + " input");
  return torch::where(finite, depth, torch::zeros_like(depth));
}

ScriptedDepthOptions scripted_depth_options(int64_t input_width, int64_t input_height,
                                            int64_t multiple_of, const std::vector<double>& mean,
                                            const std::vector<double>& std,
                                            const std::string& mean_flag) {
  if (mean.size() != 3 || std.size() != 3)
    throw_input_error(mean_flag, "the input's mean and std take three numbers each: R, G, B");
  ScriptedDepthOptions o;
  o.input_width = input_width;
  o.input_height = input_height;
  o.multiple_of = multiple_of;
  for (size_t c = 0; c < 3; ++c) {
    o.mean[c] = mean[c];
    o.std[c] = std[c];
  }
  return o;
}

}  // namespace fbd::models
