#pragma once
// Produces one simulated recording: the video with its audio track, the Livox
// anchor scan, the per-frame masks and the truth file, all under one dataset
// folder. The truth file is written last, so its presence marks a complete clip.
#include <filesystem>
#include <memory>

#include "fbd/io/manifest.h"
#include "fbd/sim/sample_library.h"
#include "fbd/sim/scenario.h"
#include "fbd/sim/sim_config.h"

namespace fbd::sim {

struct ClipPaths {
  std::filesystem::path video, lidar, pcd, truth, mask;  // relative to the dataset folder
};
ClipPaths clip_paths(const SimulationConfig& config, const std::string& clip_id);

class ClipGenerator {
 public:
  // `samples` may be null (no recorded impacts).
  ClipGenerator(const SimulationConfig& config, std::shared_ptr<const SampleLibrary> samples);

  // Writes every file of the clip and returns its manifest row.
  io::ManifestEntry generate(const ClipPlan& plan) const;

 private:
  SimulationConfig config_;
  std::shared_ptr<const SampleLibrary> samples_;
};

}  // namespace fbd::sim
