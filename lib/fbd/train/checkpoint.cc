#include "fbd/train/checkpoint.h"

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

constexpr const char* kStateKey = "fbd_train_state";

// JSON has no NaN or infinity: they travel as null.
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
double number(const json& j, double if_null) {
  return j.is_null() ? if_null : j.get<double>();
}

}  // namespace

void save_checkpoint(const fs::path& path, const torch::nn::Module& module,
                     const torch::optim::Optimizer& optimizer, const TrainState& s) {
  json rows = json::array();
  for (const auto& row : s.metrics) {
    json r = json::array();
    for (double v : row) r.push_back(number(v));
    rows.push_back(r);
  }
  json j{{"fingerprint", s.fingerprint},
         {"epochs_done", s.epochs_done},
         {"batches_done", s.batches_done},
         {"partial_sums", s.partial.sums},
         {"partial_values", s.partial.values},
         {"partial_seconds", s.partial_seconds},
         {"learning_rate", s.learning_rate},
         {"best_loss", number(s.best_loss)},
         {"best_epoch", s.best_epoch},
         {"epochs_since_best", s.epochs_since_best},
         {"epochs_since_drop", s.epochs_since_drop},
         {"finished", s.finished},
         {"finish_reason", s.finish_reason},
         {"columns", s.columns},
         {"metrics", rows}};
  torch::serialize::OutputArchive archive, model, optim;
  module.save(model);
  optimizer.save(optim);
  archive.write("model", model);
  archive.write("optimizer", optim);
  archive.write(kStateKey, c10::IValue(j.dump()));
  save_archive_atomic(path, archive);
}

TrainState load_checkpoint(const fs::path& path, torch::nn::Module& module,
                           torch::optim::Optimizer& optimizer) {
  torch::serialize::InputArchive archive, model, optim;
  c10::IValue value;
  try {
    verify_zip_archive(path);
  } catch (const Error& e) {
    throw_input_error(path.string(), e.reason() + "; remove it to start the run again");
  }
  try {
    archive.load_from(path.string());
    if (!archive.try_read(kStateKey, value) || !value.isString())
      throw_input_error(path.string(), "not an fbd-train checkpoint");
    archive.read("model", model);
    archive.read("optimizer", optim);
    module.load(model);
    optimizer.load(optim);
  } catch (const c10::Error& e) {
    throw_input_error(path.string(), "unreadable checkpoint (" +
                                         std::string(e.what_without_backtrace()) +
                                         "); remove it to start the run again");
  }
  try {
    const json j = json::parse(value.toStringRef());
    TrainState s;
    s.fingerprint = j.at("fingerprint");
    s.epochs_done = j.at("epochs_done");
    s.batches_done = j.at("batches_done");
    s.partial.sums = j.at("partial_sums").get<std::map<std::string, double>>();
    s.partial.values = j.at("partial_values").get<std::map<std::string, std::vector<double>>>();
    s.partial_seconds = j.at("partial_seconds");
    s.learning_rate = j.at("learning_rate");
    s.best_loss = number(j.at("best_loss"), std::numeric_limits<double>::infinity());
    s.best_epoch = j.at("best_epoch");
    s.epochs_since_best = j.at("epochs_since_best");
    s.epochs_since_drop = j.at("epochs_since_drop");
    s.finished = j.at("finished");
    s.finish_reason = j.at("finish_reason");
    s.columns = j.at("columns").get<std::vector<std::string>>();
    for (const auto& r : j.at("metrics")) {
      std::vector<double> row;
      for (const auto& v : r) row.push_back(number(v, std::nan("")));
      s.metrics.push_back(row);
    }
    return s;
  } catch (const json::exception& e) {
    throw_input_error(path.string(), std::string("damaged checkpoint state (") + e.what() + ")");
  }
}

}  // namespace fbd::train
