#include "fbd/models/imported_weights.h"

#include <torch/serialize.h>

#include <fstream>
#include <iterator>
#include <set>
#include <vector>

#include "fbd/core/error.h"
#include "fbd/core/zip_archive.h"

namespace fbd::models {

namespace {

std::string first_names(const std::vector<std::string>& names) {
  std::string s;
  for (size_t i = 0; i < names.size() && i < 3; ++i) s += (i ? ", " : "") + names[i];
  if (names.size() > 3) s += " and " + std::to_string(names.size() - 3) + " more";
  return s;
}

const c10::IValue* entry(const c10::Dict<c10::IValue, c10::IValue>& dict, const std::string& key) {
  const auto it = dict.find(c10::IValue(key));
  return it == dict.end() ? nullptr : &it->value();
}

}  // namespace

ImportedWeights read_imported_weights(const std::filesystem::path& path,
                                      const std::string& expected_format) {
  const std::string file = path.string();
  verify_zip_archive(path);  // LibTorch does not check its checksums
  std::ifstream in(path, std::ios::binary);
  if (!in) throw_input_error(file, "cannot be opened");
  const std::vector<char> bytes((std::istreambuf_iterator<char>(in)), {});
  c10::IValue value;
  try {
    value = torch::pickle_load(bytes);
  } catch (const std::exception&) {
    throw_input_error(file, "is not a weights file written by torch.save (expected " +
                                expected_format + ", e.g. from scripts/convert_monodepth2.py)");
  }
  if (!value.isGenericDict()) throw_input_error(file, "does not hold a dict of weights");
  const auto dict = value.toGenericDict();
  const c10::IValue* format = entry(dict, "format");
  if (format == nullptr || !format->isString())
    throw_input_error(file, "has no format entry (expected " + expected_format + ")");
  ImportedWeights out;
  out.format = format->toStringRef();
  if (out.format != expected_format)
    throw_input_error(file, "holds " + out.format + ", not " + expected_format);
  auto integer = [&](const char* key) {
    const c10::IValue* v = entry(dict, key);
    return v != nullptr && v->isInt() ? v->toInt() : int64_t{0};
  };
  out.version = integer("version");
  out.trained_height = integer("trained_height");
  out.trained_width = integer("trained_width");
  const c10::IValue* weights = entry(dict, "weights");
  if (weights == nullptr || !weights->isGenericDict())
    throw_input_error(file, "has no weights entry");
  for (const auto& kv : weights->toGenericDict()) {
    if (!kv.key().isString() || !kv.value().isTensor())
      throw_input_error(file, "its weights entry holds something other than named tensors");
    out.tensors[kv.key().toStringRef()] = kv.value().toTensor();
  }
  return out;
}

void load_imported_weights(const ImportedWeights& weights, torch::nn::Module& module,
                           const std::filesystem::path& path) {
  std::map<std::string, torch::Tensor> targets;
  for (const auto& p : module.named_parameters(true)) targets[p.key()] = p.value();
  for (const auto& b : module.named_buffers(true)) targets[b.key()] = b.value();
  std::vector<std::string> missing, unused, mismatched;
  for (const auto& [name, target] : targets) {
    const auto it = weights.tensors.find(name);
    if (it == weights.tensors.end())
      missing.push_back(name);
    else if (it->second.sizes() != target.sizes())
      mismatched.push_back(name + " (" + c10::str(it->second.sizes()) + " in the file, " +
                           c10::str(target.sizes()) + " in the network)");
  }
  for (const auto& kv : weights.tensors)
    if (targets.count(kv.first) == 0) unused.push_back(kv.first);
  const std::string file = path.string();
  if (!mismatched.empty())
    throw_input_error(file, "does not fit the network: " + first_names(mismatched));
  if (!missing.empty())
    throw_input_error(file, "lacks " + first_names(missing) + " of the network");
  if (!unused.empty())
    throw_input_error(file, "holds " + first_names(unused) + ", which the network does not have");
  torch::NoGradGuard no_grad;
  for (auto& [name, target] : targets)
    target.copy_(weights.tensors.at(name).to(target.device(), target.scalar_type()));
}

}  // namespace fbd::models
