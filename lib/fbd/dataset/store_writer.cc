#include "fbd/dataset/store_writer.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>

#include <opencv2/imgproc.hpp>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/progress.h"
#include "fbd/core/seeded_draw.h"
#include "fbd/dataset/depth_samples.h"
#include "fbd/dataset/image_rows.h"
#include "fbd/dataset/multi_pair_set.h"
#include "fbd/dataset/report.h"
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
  s.write(g + "/t_video_s", q.t_video_s, {q.t_video_s.size()});
  const Dims full_dims = image_dims(rgb_full);
  s.write(g + "/" + schema::kFrameFull, stack<uint8_t>(rgb_full),
          Dims(full_dims.begin() + 1, full_dims.end()));
  s.set_attr(g, schema::kFrameFullIndexAttr, static_cast<int64_t>(q.full_frame));
  s.write(g + "/frames_crop", stack<uint8_t>(rgb_crop), image_dims(rgb_crop));
  s.write(g + "/mask_crop", stack<uint8_t>(q.crop_mask), image_dims(q.crop_mask));
  s.write(g + "/collision_label", q.collision_label, {q.collision_label.size()});
  s.write(g + "/audio", q.audio, {q.audio.size()});
  s.write(g + "/a_impact", a_impact, {a_impact.size()});
  s.write(g + "/onsets_s", q.onsets_s, {q.onsets_s.size()});
  if (!q.depth_map.empty())
    s.write(g + "/depth_map", stack<float>({q.depth_map}),
            {static_cast<uint64_t>(q.depth_map.rows), static_cast<uint64_t>(q.depth_map.cols)});
  std::vector<int32_t> vt_fps;
  std::vector<double> vt;
  for (const auto& [fps, idx] : q.fps_frames) {
    s.write(g + "/fps/" + std::to_string(fps), std::vector<int32_t>(idx.begin(), idx.end()),
            {idx.size()});
    auto it = q.video_time_s.find(fps);
    if (it != q.video_time_s.end()) vt_fps.push_back(fps), vt.push_back(it->second);
  }
  s.write(g + "/video_time_fps", vt_fps, {vt_fps.size()});
  s.write(g + "/video_time_s", vt, {vt.size()});
  const auto& e = q.entry;
  s.set_attr(g, "clip_id", q.clip_id);
  s.set_attr(g, "window_index", static_cast<int64_t>(q.window_index));
  s.set_attr(g, "split", to_string(q.split));
  s.set_attr(g, "object", e.object);
  s.set_attr(g, "material", e.material);
  s.set_attr(g, "motion", e.motion);
  s.set_attr(g, "environment", e.environment);
  s.set_attr(g, "scene", e.scene);
  s.set_attr(g, "distance_m", q.distance_m);
  s.set_attr(g, "distance_source", q.distance_source);
  s.set_attr(g, "anchor_range_m", q.anchor_range_m);
  s.set_attr(g, "anchor_spread_m", q.anchor_spread_m);
  s.set_attr(g, "device_fps", q.device_fps);
  s.set_attr(g, "source_width", static_cast<int64_t>(q.source_width));
  s.set_attr(g, "source_height", static_cast<int64_t>(q.source_height));
  s.set_attr(g, "rotation_deg", static_cast<int64_t>(q.rotation_deg));
  s.set_attr(g, "time_mapping", q.time_mapping);
  s.set_attr(g, "source_video", e.video.generic_string());
  s.set_attr(g, "crop_box",
             std::to_string(q.crop_box.x) + "," + std::to_string(q.crop_box.y) + "," +
                 std::to_string(q.crop_box.width) + "," + std::to_string(q.crop_box.height));
  s.set_attr(g, "audio_rate_hz", static_cast<int64_t>(q.audio_rate_hz));
  s.set_attr(g, "audio_t0_s", q.audio_t0_s);
  s.set_attr(g, "a_impact_t0_s", q.a_impact_t0_s);
  s.set_attr(g, "t_collision_est_s", q.t_collision_est_s);
  s.set_enum_attr(g, "video_time_source", to_string(q.video_time_source),
                  video_time_source_names());
  s.set_attr(g, "mask_iou", q.mask_iou);
}

}  // namespace

void write_clip_part(const fs::path& path, const ProcessedClip& clip) {
  H5Store s = H5Store::create(path);
  for (size_t i = 0; i < clip.sequences.size(); ++i) {
    const Sequence& q = clip.sequences[i];
    const std::string g = "/seq/" + q.id;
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
    const std::string pg = "/pairs/" + q.id;
    s.write(pg + "/flow", stack<int16_t>(flow), image_dims(flow));
    s.write(pg + "/mask", stack<uint8_t>(mask), image_dims(mask));
    s.write(pg + "/audio", audio, {pairs.size(), audio_len});
    s.write(pg + "/label", label, {label.size()});
    s.write(pg + "/kind", kind, {kind.size()});
    s.write(pg + "/frame", frame, {frame.size()});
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
    if (!p.exists("/seq")) continue;
    for (const auto& id : p.children("/seq")) {
      SequenceRef r;
      r.part = part;
      r.id = id;
      r.split = parse_split(p.attr_string("/seq/" + id, "split"));
      r.object = p.attr_string("/seq/" + id, "object");
      r.a_impact = p.read<float>("/seq/" + id + "/a_impact");
      refs.push_back(std::move(r));
    }
  }
  AssemblySummary sum;
  H5Store store = H5Store::create(store_path);
  store.set_attr("/", "format", std::string(schema::kFormat));
  store.set_attr("/", "schema_version", int64_t{schema::kSchemaVersion});
  store.set_attr("/", "tool", io::version_line());
  store.set_attr("/", "config", provenance_config);
  store.create_group("/sequences");
  std::vector<std::string> ids;
  for (const auto& r : refs) ids.push_back(r.id);
  store.write_strings("/index/sequences", ids);

  Progress progress("assemble", static_cast<int64_t>(refs.size()), "sequences");
  for (size_t i = 0; i < refs.size(); ++i) {
    const SequenceRef& r = refs[i];
    H5Store p = H5Store::open_read(r.part);
    const std::string src = "/seq/" + r.id, dst = "/sequences/" + r.id;
    // Sequence datasets and attributes.
    for (const auto& name : p.children(src)) {
      const std::string from = src + "/" + name;
      if (name == "fps") {
        for (const auto& f : p.children(from))
          copy_dataset<int32_t>(p, store, from + "/" + f, dst + "/fps/" + f);
      } else if (name == schema::kFrameFull || name == "frames_crop" || name == "mask_crop" ||
                 name == "collision_label") {
        copy_dataset<uint8_t>(p, store, from, dst + "/" + name);
      } else if (name == "t_video_s" || name == "onsets_s" || name == "video_time_s") {
        copy_dataset<double>(p, store, from, dst + "/" + name);
      } else if (name == "video_time_fps") {
        copy_dataset<int32_t>(p, store, from, dst + "/" + name);
      } else {
        copy_dataset<float>(p, store, from, dst + "/" + name);
      }
    }
    for (const char* a : {"clip_id", "split", "object", "material", "motion", "environment",
                          "distance_source", "time_mapping", "source_video", "crop_box"})
      store.set_attr(dst, a, p.attr_string(src, a));
    // Part files of an older build have no scene: the recording is its own.
    store.set_attr(dst, "scene", p.has_attr(src, "scene") ? p.attr_string(src, "scene") : "");
    for (const char* a : {"distance_m", "anchor_range_m", "anchor_spread_m", "device_fps",
                          "audio_t0_s", "a_impact_t0_s", "t_collision_est_s", "mask_iou"})
      store.set_attr(dst, a, p.attr_double(src, a));
    for (const char* a : {"window_index", "source_width", "source_height", "rotation_deg",
                          "audio_rate_hz", schema::kFrameFullIndexAttr})
      store.set_attr(dst, a, p.attr_int(src, a));
    const VideoTimeSource vts = parse_video_time_source(p.attr_enum(src, "video_time_source"));
    store.set_enum_attr(dst, "video_time_source", to_string(vts), video_time_source_names());
    ++sum.sequences;

    // Pairs: the other-object impact clip comes from a sequence of the same
    // split showing a different object, drawn by seed.
    const std::string pg = "/pairs/" + r.id;
    if (p.exists(pg)) {
      const std::string out = "/pairs/" + to_string(r.split);
      Dims d;
      auto audio = p.read<float>(pg + "/audio", &d);
      const auto kind = p.read<int32_t>(pg + "/kind");
      std::vector<size_t> partners;
      for (size_t j = 0; j < refs.size(); ++j)
        if (j != i && refs[j].split == r.split && refs[j].object != r.object) partners.push_back(j);
      SeededDraw draw(mix_seed(c.seed, hash_text(r.id)));
      std::vector<int32_t> audio_seq(kind.size(), static_cast<int32_t>(i));
      std::vector<uint8_t> keep(kind.size(), 1);
      for (size_t k = 0; k < kind.size(); ++k) {
        if (kind[k] != static_cast<int32_t>(PairKind::kOtherImpact)) continue;
        if (partners.empty()) {
          keep[k] = 0;  // nobody else to borrow from: drop rather than mislabel
          continue;
        }
        const size_t j = partners[draw.index(partners.size())];
        std::vector<float> a = refs[j].a_impact;
        a.resize(d[1], 0.0f);
        std::copy(a.begin(), a.end(), audio.begin() + static_cast<long>(k * d[1]));
        audio_seq[k] = static_cast<int32_t>(j);
      }
      auto select = [&](auto values, uint64_t row) {
        decltype(values) outv;
        for (size_t k = 0; k < keep.size(); ++k)
          if (keep[k])
            outv.insert(outv.end(), values.begin() + static_cast<long>(k * row),
                        values.begin() + static_cast<long>((k + 1) * row));
        return outv;
      };
      const uint64_t kept = static_cast<uint64_t>(std::count(keep.begin(), keep.end(), 1));
      if (kept > 0) {
        auto rows = [&](const std::string& name, auto tag) {
          using T = decltype(tag);
          Dims dd;
          auto v = p.read<T>(pg + "/" + name, &dd);
          uint64_t row = 1;
          for (size_t q = 1; q < dd.size(); ++q) row *= dd[q];
          dd[0] = kept;
          store.append(out + "/" + name, select(v, row), dd);
        };
        rows("flow", int16_t{});
        rows("mask", uint8_t{});
        rows("label", uint8_t{});
        rows("kind", int32_t{});
        rows("frame", int32_t{});
        store.append(out + "/audio", select(audio, d[1]), {kept, d[1]});
        store.append(out + "/sequence",
                     select(std::vector<int32_t>(kind.size(), static_cast<int32_t>(i)), 1), {kept});
        store.append(out + "/audio_sequence", select(audio_seq, 1), {kept});
        (r.split == Split::kTrain ? sum.pairs_train : sum.pairs_test) += static_cast<int>(kept);
      }
    }

    // Depth samples: their own stage (depth_samples.h).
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
      store.set_attr(pg, "audio_rate_hz", static_cast<int64_t>(c.audio_rate_hz));
      store.set_attr(pg, schema::kFlowScaleAttr, schema::kFlowScalePx);
    }
    if (store.exists(dg)) {
      store.set_attr(dg, "audio_rate_hz", static_cast<int64_t>(c.audio_rate_hz));
      store.set_attr(dg, "video_sample_meaning",
                     std::string("index in audio of the video collision time"));
    }
  }
  store.commit();
  return sum;
}

}  // namespace fbd::dataset
