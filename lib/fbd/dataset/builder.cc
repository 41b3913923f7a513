#include "fbd/dataset/builder.h"

#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <mutex>
#include <optional>

#include "fbd/core/config_text.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/core/material.h"
#include "fbd/core/parallel.h"
#include "fbd/core/progress.h"
#include "fbd/dataset/clip_processor.h"
#include "fbd/dataset/label_overrides.h"
#include "fbd/dataset/report.h"
#include "fbd/dataset/splits.h"
#include "fbd/dataset/store_writer.h"
#include "fbd/io/manifest.h"
#include "fbd/io/media_reader.h"
#include "fbd/io/rig.h"

namespace fbd::dataset {
namespace fs = std::filesystem;

namespace {

std::string config_text(const BuildConfig& c) {
  ConfigText t;
  t.comment("fbd-build-dataset settings of this store");
  visit_build_fields([&](const char* name, auto member, const char*) { t.add(name, c.*member); });
  return t.str();
}

std::string reason_of(const std::exception_ptr& e) {
  try {
    std::rethrow_exception(e);
  } catch (const std::exception& x) {
    return x.what();
  }
}

// A frame-rate variant above a clip's own rate would keep every frame and be
// labelled with a rate it does not have. Probing the clips first refuses it
// before any work; clips that cannot be probed fail later, one by one.
void check_rates_against_clips(const BuildConfig& c, const io::Manifest& manifest,
                               const std::vector<size_t>& clips) {
  const int fastest = *std::max_element(c.fps_variants.begin(), c.fps_variants.end());
  std::vector<std::string> slow;
  for (size_t i : clips) {
    double fps = 0;
    try {
      const io::MediaInfo info = io::probe_media(manifest.resolve(manifest.entries[i].video));
      if (info.video)
        fps = info.video->nominal_frame_rate.to_double() / info.time_mapping.video_scale;
    } catch (const Error&) {
      continue;
    }
    // A few per cent of slack: phones record 239.76 or drop a frame or two.
    if (fps > 0 && fastest > 1.03 * fps)
      slow.push_back(manifest.entries[i].clip_id + " (" + std::to_string(std::lround(fps)) +
                     " fps)");
  }
  if (slow.empty()) return;
  std::string list;
  for (size_t k = 0; k < slow.size() && k < 5; ++k) list += (k ? ", " : "") + slow[k];
  if (slow.size() > 5) list += " and " + std::to_string(slow.size() - 5) + " more";
  throw_input_error("fps-variants", std::to_string(fastest) + " fps is above the frame rate of " +
                                        std::to_string(slow.size()) + " clip" +
                                        (slow.size() > 1 ? "s" : "") + ": " + list +
                                        "; ask only for rates the slowest clip has");
}

}  // namespace

BuildSummary build_dataset(const BuildConfig& c, bool merge_only) {
  validate(c);
  const io::Manifest manifest = io::read_manifest(c.manifest);
  if (manifest.entries.empty()) throw_input_error(c.manifest.string(), "lists no clips");
  std::optional<io::Rig> rig;
  if (!c.rig.empty()) rig = io::read_rig(c.rig);
  const auto [shard_i, shard_n] = parse_shard(c.shard);
  const std::vector<Split> splits = assign_splits(manifest.entries, c.train_share, c.seed);

  BuildSummary summary;
  std::vector<size_t> mine;
  for (size_t i = 0; i < manifest.entries.size(); ++i)
    if (static_cast<int>(i % static_cast<size_t>(shard_n)) == shard_i) mine.push_back(i);
  summary.clips = static_cast<int>(mine.size());
  auto part_of = [&](size_t i) { return c.out / "parts" / (manifest.entries[i].clip_id + ".h5"); };
  // A merge with nothing to merge would replace an assembled store (its
  // parts are gone once it is) with an empty one.
  if (merge_only) {
    bool any = false;
    for (size_t i = 0; i < manifest.entries.size() && !any; ++i) any = part_complete(part_of(i));
    if (!any)
      throw_input_error((c.out / "parts").string(),
                        "holds no complete part file to merge (build the shards first; an "
                        "assembled store.h5 is left as it is)");
  }
  // Hand labels and boxes are read before anything is written, so a bad one
  // leaves no output behind.
  const LabelOverrides labels =
      c.labels.empty() || merge_only ? LabelOverrides{} : read_label_overrides(c.labels);
  const BoxOverrides boxes =
      c.boxes.empty() || merge_only ? BoxOverrides{} : read_box_overrides(c.boxes);
  if (!merge_only) {
    std::vector<size_t> todo;
    for (size_t i : mine)
      if (!part_complete(part_of(i))) todo.push_back(i);
    check_rates_against_clips(c, manifest, todo);
  }
  fs::create_directories(c.out / "parts");

  std::vector<ClipReport> reports(manifest.entries.size());
  std::vector<std::vector<EventRow>> events(manifest.entries.size());
  std::vector<bool> ok(manifest.entries.size(), false);
  std::mutex mutex;
  if (!merge_only) {
    const ClipProcessor processor(c, manifest, rig, labels, boxes);
    log::info("building ", mine.size(), " clips from ", c.manifest.string(), " into ",
              c.out.string(), shard_n > 1 ? " (shard " + c.shard + ")" : "");
    Progress progress("build", static_cast<int64_t>(mine.size()), "clips");
    const auto errors = parallel_for(static_cast<int64_t>(mine.size()), [&](int64_t k) {
      const size_t i = mine[static_cast<size_t>(k)];
      const io::ManifestEntry& e = manifest.entries[i];
      if (part_complete(part_of(i))) {
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.skipped;
      } else {
        if (!e.material.empty()) parse_material(e.material);  // unknown material: this clip fails
        const ProcessedClip clip = processor.process(e, splits[i]);
        write_clip_part(part_of(i), clip);
        std::lock_guard<std::mutex> lock(mutex);
        ++summary.built;
      }
      progress.advance();
    });
    progress.finish();
    for (size_t k = 0; k < mine.size(); ++k) {
      if (!errors[k]) continue;
      const size_t i = mine[k];
      const std::string why = reason_of(errors[k]);
      log::error(manifest.entries[i].clip_id, ": ", why);
      summary.failed.push_back(manifest.entries[i].clip_id + ": " + why);
      reports[i].clip_id = manifest.entries[i].clip_id;
      reports[i].status = ClipStatus::kFailed;
      reports[i].reason = why;
    }
  }
  if (shard_n > 1 && !merge_only) return summary;

  // Assemble every complete part of the manifest, in manifest order.
  std::vector<fs::path> parts;
  BuildTotals totals;
  for (size_t i = 0; i < manifest.entries.size(); ++i) {
    if (part_complete(part_of(i))) {
      const PartSummary ps = read_part_summary(part_of(i));
      reports[i] = ps.report;
      events[i] = ps.events;
      parts.push_back(part_of(i));
      ok[i] = true;
    } else if (reports[i].clip_id.empty()) {
      reports[i].clip_id = manifest.entries[i].clip_id;
      reports[i].status = ClipStatus::kFailed;
      reports[i].reason =
          merge_only ? "no complete part file (build its shard first)" : "not built";
      if (merge_only) summary.failed.push_back(reports[i].clip_id + ": " + reports[i].reason);
    }
  }
  const AssemblySummary a = assemble_store(parts, c.out / "store.h5", c, config_text(c));
  summary.assembled = true;
  std::vector<EventRow> all_events;
  for (const auto& ev : events) all_events.insert(all_events.end(), ev.begin(), ev.end());
  totals.clips = static_cast<int>(manifest.entries.size());
  totals.failed = static_cast<int>(std::count(ok.begin(), ok.end(), false));
  totals.sequences = a.sequences;
  totals.pairs_train = a.pairs_train;
  totals.pairs_test = a.pairs_test;
  totals.depth_train = a.depth_train;
  totals.depth_test = a.depth_test;
  totals.multi_train = a.multi_train;
  totals.multi_test = a.multi_test;
  totals.default_intrinsics = !rig.has_value();
  totals.hfov_deg = c.hfov_deg;
  totals.video_time_source =
      c.oracle_video_time ? VideoTimeSource::kOracle : VideoTimeSource::kDetected;
  write_report(c.out, reports, all_events, totals);
  // The store holds everything the parts did; they only served resumption.
  // Moved aside in one step before removal, so a run killed while removing
  // leaves all of them or none, never a few that a merge would take for the
  // whole dataset.
  if (!c.keep_parts) {
    const fs::path doomed = c.out / (".parts-removed-" + std::to_string(::getpid()));
    std::error_code ec;
    fs::rename(c.out / "parts", doomed, ec);
    if (!ec) fs::remove_all(doomed, ec);
    if (ec) log::warn((c.out / "parts").string(), ": could not remove: ", ec.message());
  }
  log::info("store: ", (c.out / "store.h5").string(), " (", a.sequences, " sequences, ",
            a.pairs_train + a.pairs_test, " pairs, ", a.depth_train + a.depth_test,
            " depth samples); report: ", (c.out / "report.md").string());
  return summary;
}

}  // namespace fbd::dataset
