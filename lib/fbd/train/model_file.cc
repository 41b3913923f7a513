#include "fbd/train/model_file.h"

#include <torch/serialize.h>

#include <cmath>
#include <nlohmann/json.hpp>

#include "fbd/core/error.h"
#include "fbd/core/zip_archive.h"
#include "fbd/train/archive_file.h"

namespace fbd::train {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

constexpr const char* kInfoKey = "fbd_model_info";
constexpr const char* kFormat = "fbd-model";
constexpr int kFormatVersion = 1;

torch::serialize::InputArchive open_archive(const fs::path& path) {
  if (!fs::exists(path)) throw_input_error(path.string(), "no such model file");
  // LibTorch does not check the archive's checksums: a damaged weight would
  // load as another number.
  verify_zip_archive(path);
  torch::serialize::InputArchive archive;
  try {
    archive.load_from(path.string());
  } catch (const c10::Error&) {
    throw_input_error(path.string(), "not a model file (LibTorch cannot read it)");
  }
  return archive;
}

ModelInfo info_from(torch::serialize::InputArchive& archive, const fs::path& path) {
  c10::IValue value;
  bool found = false;
  try {
    found = archive.try_read(kInfoKey, value);
  } catch (const c10::Error& e) {
    throw_input_error(path.string(), "not a readable model file (" +
                                         std::string(e.what_without_backtrace()) + ")");
  }
  if (!found || !value.isString())
    throw_input_error(path.string(), "not an fbd model file (no model information inside)");
  try {
    const json j = json::parse(value.toStringRef());
    if (j.at("format") != kFormat) throw_input_error(path.string(), "not an fbd model file");
    if (j.at("format_version").get<int>() > kFormatVersion)
      throw_input_error(path.string(), "written by a newer fbd-train (format version " +
                                           std::to_string(j.at("format_version").get<int>()) + ")");
    ModelInfo info;
    info.task = parse_task(j.at("task"));
    info.options_json = j.at("options").dump();
    info.config_text = j.at("config");
    info.store.path = j.at("store").at("path");
    info.store.schema_version = j.at("store").at("schema_version");
    info.store.fingerprint = j.at("store").at("fingerprint");
    info.store.sequences = j.at("store").at("sequences");
    info.train_sequences = j.at("train_sequences").get<std::vector<std::string>>();
    info.val_sequences = j.at("val_sequences").get<std::vector<std::string>>();
    info.epoch = j.at("epoch");
    info.val_loss = j.at("val_loss").is_null() ? std::nan("") : j.at("val_loss").get<double>();
    info.tool = j.value("tool", "");
    return info;
  } catch (const json::exception& e) {
    throw_input_error(path.string(), std::string("damaged model information (") + e.what() + ")");
  }
}

}  // namespace

void save_model(const fs::path& path, const torch::nn::Module& module, const ModelInfo& info) {
  json j{{"format", kFormat},
         {"format_version", kFormatVersion},
         {"task", to_string(info.task)},
         {"options", json::parse(info.options_json)},
         {"config", info.config_text},
         {"store",
          {{"path", info.store.path},
           {"schema_version", info.store.schema_version},
           {"fingerprint", info.store.fingerprint},
           {"sequences", info.store.sequences}}},
         {"train_sequences", info.train_sequences},
         {"val_sequences", info.val_sequences},
         {"epoch", info.epoch},
         {"val_loss", std::isfinite(info.val_loss) ? json(info.val_loss) : json(nullptr)},
         {"tool", info.tool}};
  torch::serialize::OutputArchive archive;
  module.save(archive);
  archive.write(kInfoKey, c10::IValue(j.dump()));
  save_archive_atomic(path, archive);
}

ModelInfo read_model_info(const fs::path& path) {
  auto archive = open_archive(path);
  return info_from(archive, path);
}

void load_model_weights(const fs::path& path, torch::nn::Module& module, Task expected) {
  auto archive = open_archive(path);
  const ModelInfo info = info_from(archive, path);
  if (info.task != expected)
    throw_input_error(path.string(), "is a model of the " + to_string(info.task) + " task, not " +
                                         to_string(expected));
  try {
    module.load(archive);
  } catch (const c10::Error& e) {
    throw_input_error(path.string(), "its weights do not fit this network (" +
                                         std::string(e.what_without_backtrace()) + ")");
  }
}

}  // namespace fbd::train
