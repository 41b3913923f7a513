#pragma once
// The training/evaluation store (schema in docs/formats.md). Each clip is
// first written to its own part file (parts/<clip_id>.h5, atomically), which
// makes builds resumable clip by clip and lets shards build in parallel; the
// parts are then assembled into store.h5, where the pair sets get their
// cross-sequence audio and the depth samples are cut.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/dataset/build_config.h"
#include "fbd/dataset/clip_processor.h"

namespace fbd::dataset {

void write_clip_part(const std::filesystem::path& path, const ProcessedClip& clip);

// The report row and event rows a part file carries (for resumed builds).
struct PartSummary {
  ClipReport report;
  std::vector<EventRow> events;
};
PartSummary read_part_summary(const std::filesystem::path& path);
bool part_complete(const std::filesystem::path& path);

struct AssemblySummary {
  int sequences = 0;
  int pairs_train = 0, pairs_test = 0;
  int depth_train = 0, depth_test = 0;
  int multi_train = 0, multi_test = 0;
};

// Joins the part files (in this order) into `store_path`, replacing it only on success.
AssemblySummary assemble_store(const std::vector<std::filesystem::path>& parts,
                               const std::filesystem::path& store_path, const BuildConfig& config,
                               const std::string& provenance_config);

}  // namespace fbd::dataset
