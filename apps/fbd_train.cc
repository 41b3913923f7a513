// fbd-train: the study's networks trained on the store (docs/training.md).
#include <unistd.h>

#include <cstdlib>

#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"
#include "fbd/train/train_config.h"
#include "fbd/train/trainer.h"

int main(int argc, char** argv) {
  // LibTorch's OpenMP threads spin while they wait; on a shared 2-core
  // machine that made training 10-30x slower. libgomp reads the policy once,
  // when it loads, so the command restarts itself with it set unless the
  // user chose one.
  if (!std::getenv("OMP_WAIT_POLICY")) {
    ::setenv("OMP_WAIT_POLICY", "PASSIVE", 1);
    ::execv("/proc/self/exe", argv);  // on failure, go on as we are
  }
  fbd::tool::Command cmd(
      "fbd-train",
      "Train a network of the study on a store from fbd-build-dataset: 'audio' (the audio "
      "encoder, as a material classifier), 'mavnet' (audio-visual correspondence and "
      "masks) or 'depth' (the depth regressor). Rerunning the same command resumes.");
  fbd::train::TrainConfig shown;
  fbd::tool::FieldOptions<fbd::train::TrainConfig> fields(
      cmd.app(), shown, [](auto v) { fbd::train::visit_train_fields(v); });
  std::string task;
  cmd.app()
      .add_option("task", task, "audio, mavnet or depth")
      ->required()
      ->check(CLI::IsMember({"audio", "mavnet", "depth"}));
  cmd.app().get_option("--data")->required();
  cmd.app().get_option("--out")->required();
  bool interrupted = false;
  const int code = cmd.run(argc, argv, [&] {
    auto config = fields.apply(fbd::train::train_profile(fields.parsed().profile, task));
    config.task = task;
    interrupted = fbd::train::train(config).interrupted;
  });
  // 130: the conventional status of a run stopped by SIGINT; its checkpoint is written.
  return code == 0 && interrupted ? 130 : code;
}
