#pragma once
// fbd-simulate's job: a complete recording-day dataset in the formats a real
// session produces (docs/formats.md): manifest.csv, rig.toml, clips/, lidar/,
// truth/. Parallel over clips, deterministic per seed, resumable.
#include <string>
#include <vector>

#include "fbd/sim/sim_config.h"

namespace fbd::sim {

struct SimulationSummary {
  int generated = 0;
  int skipped = 0;  // complete from an earlier run
  std::vector<std::string> failed;  // "clip: reason"
};

// Validates everything first (nothing is written for bad settings), then
// writes the dataset. A clip whose truth file exists is complete and skipped.
// Failing clips are reported and left out of the manifest; the others still run.
SimulationSummary simulate_dataset(const SimulationConfig& config);

}  // namespace fbd::sim
