#include "fbd/dataset/store_writer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/progress.h"
#include "fbd/dataset/depth_samples.h"
#include "fbd/dataset/image_rows.h"
#include "fbd/dataset/multi_pair_set.h"
#include "fbd/dataset/report.h"
#include "fbd/dataset/single_pair_set.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/io/versions.h"
#include "fbd/vision/optical_flow.h"

namespace fbd::dataset {
namespace fs = std::filesystem;
using io::Dims;
using io::H5Store;

namespace {

std::string csv_line(const std::vector<std::string>& header,
                     const std::vector<std::string>& cells) {
  io::CsvWriter w(header);
  w.add_row(cells);
  return w.str();
}

void write_sequence(H5Store& s, const std::string& g, const Sequence& q,
                    const std::vector<float>& a_impact) {
  std::vector<cv::Mat> rgb_full(1), rgb_crop;
  cv::cvtColor(q.full, rgb_full[0], cv::COLOR_BGR2RGB);
  for (const auto& m : q.crop) {
    cv::Mat r;
    cv::cvtColor(m, r, cv::COLOR_BGR2RGB);
    rgb_crop.push_back(r);
  }
  s.write(schema::in(g, schema::kTimes), q.t_video_s, {q.t_video_s.size()});
  const Dims full_dims = image_dims(rgb_full);
  s.write(schema::in(g, schema::kFrameFull), stack<uint8_t>(rgb_full),
          Dims(full_dims.begin() + 1, full_dims.end()));
  s.set_attr(g, schema::kFrameFullIndexAttr, static_cast<int64_t>(q.full_frame));
  s.write(schema::in(g, schema::kFramesCrop), stack<uint8_t>(rgb_crop), image_dims(rgb_crop));
  s.write(schema::in(g, schema::kMaskCrop), stack<uint8_t>(q.crop_mask), image_dims(q.crop_mask));
  s.write(schema::in(g, schema::kCollisionLabel), q.collision_label, {q.collision_label.size()});
  s.write(schema::in(g, schema::kAudio), q.audio, {q.audio.size()});
  s.write(schema::in(g, schema::kImpactAudio), a_impact, {a_impact.size()});
  s.write(schema::in(g, schema::kOnsets), q.onsets_s, {q.onsets_s.size()});
  if (!q.depth_map.empty())
    s.write(schema::in(g, schema::kDepthMap), stack<float>({q.depth_map}),
            {static_cast<uint64_t>(q.depth_map.rows), static_cast<uint64_t>(q.depth_map.cols)});
  std::vector<int32_t> vt_fps;
  std::vector<double> vt;
  for (const auto& [fps, idx] : q.fps_frames) {
    s.write(schema::in(g, schema::kFpsFrames) + "/" + std::to_string(fps),
            std::vector<int32_t>(idx.begin(), idx.end()), {idx.size()});
    auto it = q.video_time_s.find(fps);
    if (it != q.video_time_s.end()) vt_fps.push_back(fps), vt.push_back(it->second);
  }
  s.write(schema::in(g, schema::kVideoTimeFps), vt_fps, {vt_fps.size()});
  s.write(schema::in(g, schema::kVideoTime), vt, {vt.size()});
  const auto& e = q.entry;
  s.set_attr(g, schema::kClipId, q.clip_id);
  s.set_attr(g, schema::kWindowIndex, static_cast<int64_t>(q.window_index));
  s.set_attr(g, schema::kSplit, to_string(q.split));
  s.set_attr(g, schema::kObject, e.object);
  s.set_attr(g, schema::kMaterial, e.material);
  s.set_attr(g, schema::kMotion, e.motion);
  s.set_attr(g, schema::kEnvironment, e.environment);
  s.set_attr(g, schema::kScene, e.scene);
  s.set_attr(g, schema::kDistance, q.distance_m);
  s.set_attr(g, schema::kDistanceSource, q.distance_source);
  s.set_attr(g, schema::kAnchorRange, q.anchor_range_m);
  s.set_attr(g, schema::kAnchorSpread, q.anchor_spread_m);
  s.set_attr(g, schema::kDeviceFps, q.device_fps);
  s.set_attr(g, schema::kSourceWidth, static_cast<int64_t>(q.source_width));
  s.set_attr(g, schema::kSourceHeight, static_cast<int64_t>(q.source_height));
  s.set_attr(g, schema::kRotation, static_cast<int64_t>(q.rotation_deg));
  s.set_attr(g, schema::kTimeMapping, q.time_mapping);
  s.set_attr(g, schema::kSourceVideo, e.video.generic_string());
  s.set_attr(g, schema::kCropBox,
             std::to_string(q.crop_box.x) + "," + std::to_string(q.crop_box.y) + "," +
                 std::to_string(q.crop_box.width) + "," + std::to_string(q.crop_box.height));
  s.set_attr(g, schema::kAudioRateAttr, static_cast<int64_t>(q.audio_rate_hz));
  s.set_attr(g, schema::kAudioStart, q.audio_t0_s);
  s.set_attr(g, schema::kImpactAudioStart, q.a_impact_t0_s);
  s.set_attr(g, schema::kCollisionEstimate, q.t_collision_est_s);
  s.set_enum_attr(g, schema::kVideoTimeSourceAttr, to_string(q.video_time_source),
                  video_time_source_names());
  s.set_attr(g, schema::kMaskIou, q.mask_iou);
}

}  // namespace

void write_clip_part(const fs::path& path, const ProcessedClip& clip) {
  H5Store s = H5Store::create(path);
  for (size_t i = 0; i < clip.sequences.size(); ++i) {
    const Sequence& q = clip.sequences[i];
    const std::string g = schema::part_sequence(q.id);
    write_sequence(s, g, q, clip.a_impact[i]);
    const auto& pairs = clip.pairs[i];
    if (pairs.empty()) continue;
    // A pair's image is its sequence's crop at `frame`: the store keeps it
    // there only, and the pair refers to it.
    std::vector<cv::Mat> flow, mask;
    std::vector<float> audio;
    std::vector<uint8_t> label;
    std::vector<int32_t> kind, frame;
    const size_t audio_len = clip.a_impact[i].size();
    for (const Pair& p : pairs) {
      flow.push_back(schema::quantise_flow(p.flow));
      mask.push_back(p.mask);
      std::vector<float> a = p.audio;
      a.resize(audio_len, 0.0f);
      audio.insert(audio.end(), a.begin(), a.end());
      label.push_back(p.label);
      kind.push_back(static_cast<int32_t>(p.kind));
      frame.push_back(p.frame);
    }
    const std::string pg = schema::part_pairs(q.id);
    s.write(schema::in(pg, schema::kFlow), stack<int16_t>(flow), image_dims(flow));
    s.write(schema::in(pg, schema::kMask), stack<uint8_t>(mask), image_dims(mask));
    s.write(schema::in(pg, schema::kAudio), audio, {pairs.size(), audio_len});
    s.write(schema::in(pg, schema::kLabel), label, {label.size()});
    s.write(schema::in(pg, schema::kKind), kind, {kind.size()});
    s.write(schema::in(pg, schema::kFrame), frame, {frame.size()});
  }
  s.set_attr("/", "clip_id", clip.report.clip_id);
  s.set_attr("/", "report", csv_line(report_columns(), report_cells(clip.report)));
  io::CsvWriter ev(event_columns());
  for (const auto& q : clip.sequences)
    for (const auto& e : q.events) ev.add_row(event_cells(e));
  s.set_attr("/", "events", ev.str());
  s.set_attr("/", "complete", int64_t{1});
  s.commit();
}

bool part_complete(const fs::path& path) {
  if (!fs::exists(path)) return false;
  try {
    H5Store s = H5Store::open_read(path);
    return s.has_attr("/", "complete") && s.attr_int("/", "complete") == 1;
  } catch (const Error&) {
    return false;
  }
}

PartSummary read_part_summary(const fs::path& path) {
  H5Store s = H5Store::open_read(path);
  PartSummary out;
  const io::CsvTable rep = io::CsvTable::parse(s.attr_string("/", "report"), path.string());
  std::vector<std::string> cells;
  for (const auto& h : rep.header()) cells.push_back(rep.cell(0, h));
  out.report = report_from_cells(rep.header(), cells);
  const io::CsvTable ev = io::CsvTable::parse(s.attr_string("/", "events"), path.string());
  for (size_t r = 0; r < ev.rows(); ++r) {
    std::vector<std::string> c;
    for (const auto& h : ev.header()) c.push_back(ev.cell(r, h));
    out.events.push_back(event_from_cells(c));
  }
  return out;
}

namespace {

template <typename T>
void copy_dataset(H5Store& from, H5Store& to, const std::string& src, const std::string& dst) {
  Dims d;
  auto v = from.read<T>(src, &d);
  to.write(dst, v, d);
}

}  // namespace

AssemblySummary assemble_store(const std::vector<fs::path>& parts, const fs::path& store_path,
                               const BuildConfig& c, const std::string& provenance_config) {
  // Pass 1: every sequence's split, object and impact clip (small) for the
  // cross-sequence pairs.
  std::vector<SequenceRef> refs;
  for (const auto& part : parts) {
    H5Store p = H5Store::open_read(part);
    if (!p.exists(schema::kPartSequences)) continue;
    for (const auto& id : p.children(schema::kPartSequences)) {
      const std::string g = schema::part_sequence(id);
      SequenceRef r;
      r.part = part;
      r.id = id;
      r.split = parse_split(p.attr_string(g, schema::kSplit));
      r.object = p.attr_string(g, schema::kObject);
      r.a_impact = p.read<float>(schema::in(g, schema::kImpactAudio));
      refs.push_back(std::move(r));
    }
  }
  AssemblySummary sum;
  H5Store store = H5Store::create(store_path);
  store.set_attr("/", schema::kFormatAttr, std::string(schema::kFormat));
  store.set_attr("/", schema::kSchemaVersionAttr, int64_t{schema::kSchemaVersion});
  store.set_attr("/", schema::kToolAttr, io::version_line());
  store.set_attr("/", schema::kConfigAttr, provenance_config);
  store.create_group(schema::kSequences);
  std::vector<std::string> ids;
  for (const auto& r : refs) ids.push_back(r.id);
  store.write_strings(schema::kSequenceIndex, ids);

  Progress progress("assemble", static_cast<int64_t>(refs.size()), "sequences");
  for (size_t i = 0; i < refs.size(); ++i) {
    const SequenceRef& r = refs[i];
    H5Store p = H5Store::open_read(r.part);
    const std::string src = schema::part_sequence(r.id), dst = schema::sequence(r.id);
    // Sequence datasets and attributes, each by the type the schema gives it.
    for (const auto& name : p.children(src)) {
      const std::string from = schema::in(src, name);
      if (name == schema::kFpsFrames) {
        for (const auto& f : p.children(from))
          copy_dataset<int32_t>(p, store, schema::in(from, f),
                                schema::in(schema::in(dst, schema::kFpsFrames), f));
        continue;
      }
      const std::string to = schema::in(dst, name);
      switch (schema::sequence_dataset_type(name)) {
        case io::H5Type::kUInt8:
          copy_dataset<uint8_t>(p, store, from, to);
          break;
        case io::H5Type::kInt16:
          copy_dataset<int16_t>(p, store, from, to);
          break;
        case io::H5Type::kInt32:
          copy_dataset<int32_t>(p, store, from, to);
          break;
        case io::H5Type::kInt64:
          copy_dataset<int64_t>(p, store, from, to);
          break;
        case io::H5Type::kFloat32:
          copy_dataset<float>(p, store, from, to);
          break;
        case io::H5Type::kFloat64:
          copy_dataset<double>(p, store, from, to);
          break;
      }
    }
    for (const char* a : schema::kSequenceTextAttrs) store.set_attr(dst, a, p.attr_string(src, a));
    // Part files of an older build have no scene: the recording is its own.
    store.set_attr(dst, schema::kScene,
                   p.has_attr(src, schema::kScene) ? p.attr_string(src, schema::kScene) : "");
    for (const char* a : schema::kSequenceRealAttrs) store.set_attr(dst, a, p.attr_double(src, a));
    for (const char* a : schema::kSequenceIntAttrs) store.set_attr(dst, a, p.attr_int(src, a));
    const VideoTimeSource vts =
        parse_video_time_source(p.attr_enum(src, schema::kVideoTimeSourceAttr));
    store.set_enum_attr(dst, schema::kVideoTimeSourceAttr, to_string(vts),
                        video_time_source_names());
    ++sum.sequences;

    // Pairs and depth samples: their own stages.
    const int pairs = append_single_pairs(p, refs, i, c.seed, store);
    (r.split == Split::kTrain ? sum.pairs_train : sum.pairs_test) += pairs;
    const DepthSamples ds = depth_samples_of(p, src, static_cast<int32_t>(i), vts, c);
    append_depth_samples(store, r.split, ds);
    (r.split == Split::kTrain ? sum.depth_train : sum.depth_test) += static_cast<int>(ds.size());
    progress.advance();
  }
  progress.finish();
  if (c.multi_pair_share > 0) {
    for (Split split : kSplits) {
      const int singles = split == Split::kTrain ? sum.pairs_train : sum.pairs_test;
      const int made = write_multi_pairs(
          store, refs, split, static_cast<int>(std::lround(c.multi_pair_share * singles)), c);
      (split == Split::kTrain ? sum.multi_train : sum.multi_test) += made;
    }
  }
  for (Split split : kSplits) {
    const std::string pg = schema::pairs(to_string(split)), dg = schema::depth(to_string(split));
    if (store.exists(pg)) {
      store.set_attr(pg, schema::kAudioRateAttr, static_cast<int64_t>(c.audio_rate_hz));
      store.set_attr(pg, schema::kFlowScaleAttr, schema::kFlowScalePx);
    }
    if (store.exists(dg)) {
      store.set_attr(dg, schema::kAudioRateAttr, static_cast<int64_t>(c.audio_rate_hz));
      store.set_attr(dg, schema::kVideoSampleMeaningAttr,
                     std::string("index in audio of the video collision time"));
    }
  }
  store.commit();
  return sum;
}

}  // namespace fbd::dataset
