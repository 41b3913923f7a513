#pragma once
// The build report (report.md + report.csv) and events.csv, columns
// documented in docs/formats.md.
#include <filesystem>
#include <string>
#include <vector>

#include "fbd/dataset/clip_processor.h"
#include "fbd/dataset/sequence.h"

namespace fbd::dataset {

const std::vector<std::string>& report_columns();
std::vector<std::string> report_cells(const ClipReport& r);
ClipReport report_from_cells(const std::vector<std::string>& header,
                             const std::vector<std::string>& cells);

const std::vector<std::string>& event_columns();
std::vector<std::string> event_cells(const EventRow& e);
EventRow event_from_cells(const std::vector<std::string>& cells);

struct BuildTotals {
  int clips = 0, failed = 0, sequences = 0;
  int pairs_train = 0, pairs_test = 0, depth_train = 0, depth_test = 0;
  int multi_train = 0, multi_test = 0;
  bool default_intrinsics = false;  // no rig: intrinsics from resolution + FOV
  double hfov_deg = 0;
  VideoTimeSource video_time_source = VideoTimeSource::kDetected;
};

void write_report(const std::filesystem::path& folder, const std::vector<ClipReport>& rows,
                  const std::vector<EventRow>& events, const BuildTotals& totals);

}  // namespace fbd::dataset
