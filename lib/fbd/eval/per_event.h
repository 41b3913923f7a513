#pragma once
// One row of per_event.csv: what the pipeline (or a reference method) made
// of one collision of a test recording at one frame rate, beside the truth.
// Every table of an experiment is a grouping of these rows, so a reader can
// recompute any number from the CSV.
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fbd::eval {

struct EventRow {
  std::string clip_id;
  std::string sequence;  // the store's sequence id; empty for an event the store does not hold
  int fps = 0;
  std::string object, material, motion, environment;
  double distance_m = 0;                 // ground truth (LiDAR or manifest)
  std::optional<double> t_video_est_s;   // the pipeline's contact time
  std::optional<double> t_video_true_s;  // from a truth file, when there is one
  std::optional<double> t_audio_est_s;   // the impact onset, for methods that use one
  std::optional<double> est_m;           // the estimated depth; empty when a stage failed
  std::string method;
  // What failed (at most one stage is the first to fail; later ones are not run).
  bool no_onset = false;        // no impact sound found near the stored one
  bool no_mask = false;         // no object mask (or no audio-visual correspondence)
  bool no_video_event = false;  // no contact time at this rate
  std::string reason;           // the failing stage's words

  std::optional<double> abs_err_m() const;    // |est − distance|
  std::optional<double> abs_rel() const;      // |est − distance| / distance
  std::optional<double> video_err_s() const;  // t_video_est − t_video_true
};

// The column names, in file order.
const std::vector<std::string>& event_columns();

// Written under a temporary name and renamed. Empty optionals are empty
// cells; flags are 0/1.
void write_event_rows(const std::filesystem::path& path, const std::vector<EventRow>& rows);
// Throws fbd::Error (input) naming the file for a missing column or a bad value.
std::vector<EventRow> read_event_rows(const std::filesystem::path& path);

}  // namespace fbd::eval
