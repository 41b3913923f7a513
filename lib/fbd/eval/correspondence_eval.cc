#include "fbd/eval/correspondence_eval.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <map>
#include <optional>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/progress.h"
#include "fbd/dataset/store_schema.h"
#include "fbd/eval/summary.h"
#include "fbd/eval/table_cells.h"
#include "fbd/io/csv.h"
#include "fbd/train/training_store.h"

namespace fbd::eval {
namespace {

namespace fs = std::filesystem;
namespace schema = dataset::schema;

// Rows read and scored at once: their crops, flow and audio are a few MB
// for the study's 128 px crops, whatever the store's size.
constexpr uint64_t kBlockRows = 256;

// One pair set of the store (/pairs/test or /multi/test): what is needed to
// choose rows and name them, read whole (a few ints per row); the images,
// flow and audio are read per block.
struct PairGroup {
  std::string path;
  bool multi = false;
  uint64_t rows = 0;
  int crop_h = 0, crop_w = 0;
  std::vector<uint8_t> label;
  std::vector<int32_t> kind, frame, sequence;
  std::vector<std::string> set;  // per row
};

PairGroup read_group(const train::TrainingStore& ts, const std::string& path, bool multi) {
  const io::H5Store& h5 = ts.h5();
  const std::string subject = ts.path().string();
  PairGroup g;
  g.path = path;
  g.multi = multi;
  auto need = [&](const std::string& name) {
    const std::string p = path + "/" + name;
    if (!h5.exists(p)) throw_input_error(subject, "has no " + p);
    const io::Dims d = h5.dims(p);
    if (d.empty()) throw_input_error(subject, p + " is a scalar, not one entry per pair");
    return d;
  };
  g.rows = need(schema::kLabel)[0];
  std::vector<std::string> per_row{schema::kFlow, schema::kAudio, schema::kKind, schema::kFrame,
                                   schema::kSequence};
  if (multi) per_row.insert(per_row.end(), {schema::kRgb, schema::kMultiSequence});
  for (const std::string& name : per_row)
    if (need(name)[0] != g.rows)
      throw_input_error(subject, path + "/" + name + " has " + std::to_string(need(name)[0]) +
                                     " rows, " + path + "/" + schema::kLabel + " " +
                                     std::to_string(g.rows));
  const io::Dims flow = need(schema::kFlow);
  if (flow.size() != 4 || flow[3] != 2)
    throw_input_error(subject, path + "/" + schema::kFlow + " is not [P, H, W, 2]");
  g.crop_h = static_cast<int>(flow[1]);
  g.crop_w = static_cast<int>(flow[2]);
  if (multi) {
    const io::Dims rgb = need(schema::kRgb);
    if (rgb.size() != 4 || rgb[1] != flow[1] || rgb[2] != flow[2] || rgb[3] != 3)
      throw_input_error(subject,
                        path + "/" + schema::kRgb + " is not [P, H, W, 3] of the flow's size");
  }
  // The network learned on flow dequantised with the schema's scale.
  if (h5.has_attr(path, schema::kFlowScaleAttr) &&
      std::abs(h5.attr_double(path, schema::kFlowScaleAttr) - schema::kFlowScalePx) > 1e-12)
    throw_input_error(subject, path + " stores flow at another scale than " +
                                   std::to_string(schema::kFlowScalePx) + " px");

  g.label = h5.read<uint8_t>(path + "/" + schema::kLabel);
  g.kind = h5.read<int32_t>(path + "/" + schema::kKind);
  g.frame = h5.read<int32_t>(path + "/" + schema::kFrame);
  g.sequence = h5.read<int32_t>(path + "/" + schema::kSequence);
  const auto sequences = static_cast<int64_t>(ts.sequences().size());
  for (const int32_t s : g.sequence)
    if (s < 0 || s >= sequences)
      throw_input_error(subject, path + ": a pair refers to sequence " + std::to_string(s) +
                                     ", beyond the index");
  if (!multi) {
    g.set.assign(g.rows, "single");
    return g;
  }
  // As training classes them (train/mavnet_task.cc): by the synthesized
  // sequence's seq_similar.
  const auto of_row = h5.read<int32_t>(schema::in(path, schema::kMultiSequence));
  const std::string similar_path = path + "/seq_similar";
  if (!h5.exists(similar_path)) throw_input_error(subject, "has no " + similar_path);
  const auto similar = h5.read<int32_t>(similar_path);
  for (const int32_t m : of_row) {
    if (m < 0 || static_cast<size_t>(m) >= similar.size())
      throw_input_error(subject, path + ": a pair refers to synthesized sequence " +
                                     std::to_string(m) + ", beyond seq_similar");
    g.set.push_back(similar[static_cast<size_t>(m)] > 0 ? "multi_similar" : "multi_different");
  }
  return g;
}

// Scores rows `chosen` (ascending, all within [first, first + count)) of one
// group, read as one block, appending to `out`.
void score_block(const train::TrainingStore& ts, const PairGroup& g, uint64_t first, uint64_t count,
                 const std::vector<uint64_t>& chosen, const infer::CorrespondenceNet& net,
                 std::vector<PairRow>& out) {
  const io::H5Store& h5 = ts.h5();
  const std::string subject = ts.path().string();
  const size_t h = static_cast<size_t>(g.crop_h), w = static_cast<size_t>(g.crop_w);
  io::Dims audio_dims;
  const auto flow = h5.read_rows<int16_t>(g.path + "/" + schema::kFlow, first, count);
  const auto audio = h5.read_rows<float>(g.path + "/" + schema::kAudio, first, count, &audio_dims);
  const size_t audio_len = audio_dims.size() > 1 ? audio_dims[1] : 1;

  // The images: a multi pair's own; a single pair's is its sequence's
  // frames_crop[frame], read once per sequence of the block.
  std::vector<uint8_t> rgb;
  std::map<int32_t, std::pair<int32_t, std::vector<uint8_t>>> frames;  // sequence → (lo, rows)
  if (g.multi) {
    rgb = h5.read_rows<uint8_t>(g.path + "/" + schema::kRgb, first, count);
  } else {
    std::map<int32_t, std::pair<int32_t, int32_t>> range;
    for (const uint64_t r : chosen) {
      const int32_t s = g.sequence[r], f = g.frame[r];
      auto [it, added] = range.emplace(s, std::make_pair(f, f));
      it->second.first = std::min(it->second.first, f);
      it->second.second = std::max(it->second.second, f);
    }
    for (const auto& [s, lo_hi] : range) {
      const std::string path =
          schema::sequence(ts.sequences()[static_cast<size_t>(s)].id) + "/" + schema::kFramesCrop;
      if (!h5.exists(path)) throw_input_error(subject, "has no " + path);
      const io::Dims d = h5.dims(path);
      if (d.size() != 4 || d[1] != h || d[2] != w || d[3] != 3)
        throw_input_error(subject, path + " is not [N, H, W, 3] of the pairs' crop size");
      if (lo_hi.first < 0 || static_cast<uint64_t>(lo_hi.second) >= d[0])
        throw_input_error(
            subject, g.path + ": a pair names frame " +
                         std::to_string(lo_hi.first < 0 ? lo_hi.first : lo_hi.second) + " beyond " +
                         path + "'s " + std::to_string(d[0]));
      frames[s] = {lo_hi.first,
                   h5.read_rows<uint8_t>(path, static_cast<uint64_t>(lo_hi.first),
                                         static_cast<uint64_t>(lo_hi.second - lo_hi.first + 1))};
    }
  }

  std::vector<clip::PairInput> pairs;
  std::vector<std::vector<float>> sounds;
  const size_t image = h * w * 3, field = h * w * 2;
  for (const uint64_t r : chosen) {
    const size_t k = static_cast<size_t>(r - first);
    const uint8_t* pixels = nullptr;
    if (g.multi) {
      pixels = rgb.data() + k * image;
    } else {
      const auto& [lo, data] = frames.at(g.sequence[r]);
      pixels = data.data() + static_cast<size_t>(g.frame[r] - lo) * image;
    }
    clip::PairInput p;
    // The store's crops are RGB, as PairInput's are.
    p.rgb = cv::Mat(g.crop_h, g.crop_w, CV_8UC3, const_cast<uint8_t*>(pixels)).clone();
    p.flow = schema::dequantise_flow(
        cv::Mat(g.crop_h, g.crop_w, CV_16SC2, const_cast<int16_t*>(flow.data() + k * field)));
    pairs.push_back(std::move(p));
    sounds.emplace_back(audio.begin() + static_cast<std::ptrdiff_t>(k * audio_len),
                        audio.begin() + static_cast<std::ptrdiff_t>((k + 1) * audio_len));
  }
  const std::vector<infer::PairScore> scores = net.score(pairs, sounds);
  for (size_t i = 0; i < chosen.size(); ++i) {
    const uint64_t r = chosen[i];
    PairRow row;
    row.set = g.set[r];
    row.kind = g.kind[r];
    row.label = g.label[r];
    row.probability = scores[i].pair_probability;
    row.sequence = ts.sequences()[static_cast<size_t>(g.sequence[r])].id;
    row.frame = g.frame[r];
    out.push_back(std::move(row));
  }
}

double ratio(int num, int den) {
  return den > 0 ? static_cast<double>(num) / den : std::numeric_limits<double>::quiet_NaN();
}

// CSV cells: the shortest exact text; empty for an undefined ratio.
template <typename T>
std::string cell(T v) {
  if (std::isnan(v)) return "";
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

}  // namespace

std::vector<PairRow> score_test_pairs(const fs::path& store, const infer::CorrespondenceNet& net,
                                      int max_pairs_per_set) {
  if (max_pairs_per_set < 0) throw_input_error("max_pairs_per_set", "must not be negative");
  const train::TrainingStore ts = train::TrainingStore::open(store);
  const std::string singles = schema::pairs("test"), multi = schema::multi("test");
  if (!ts.h5().exists(singles + "/" + schema::kLabel))
    throw_input_error(ts.path().string(), "has no test pairs (" + singles + ")");
  std::vector<PairGroup> groups{read_group(ts, singles, false)};
  if (ts.h5().exists(multi + "/" + schema::kLabel)) groups.push_back(read_group(ts, multi, true));

  // The first max_pairs_per_set rows of each set, in store order.
  std::map<std::string, int> taken;
  std::vector<std::vector<uint64_t>> chosen(groups.size());
  int64_t total = 0;
  for (size_t i = 0; i < groups.size(); ++i)
    for (uint64_t r = 0; r < groups[i].rows; ++r)
      if (max_pairs_per_set == 0 || taken[groups[i].set[r]] < max_pairs_per_set) {
        ++taken[groups[i].set[r]];
        chosen[i].push_back(r);
        ++total;
      }

  std::vector<PairRow> out;
  out.reserve(static_cast<size_t>(total));
  Progress progress("scoring test pairs", total, "pairs");
  for (size_t i = 0; i < groups.size(); ++i) {
    const std::vector<uint64_t>& rows = chosen[i];
    // A block spans at most kBlockRows rows of the store, however sparse
    // the chosen ones are within it.
    for (size_t a = 0; a < rows.size();) {
      size_t b = a;
      while (b < rows.size() && rows[b] - rows[a] < kBlockRows) ++b;
      const std::vector<uint64_t> block(rows.begin() + static_cast<std::ptrdiff_t>(a),
                                        rows.begin() + static_cast<std::ptrdiff_t>(b));
      score_block(ts, groups[i], rows[a], rows[b - 1] - rows[a] + 1, block, net, out);
      progress.advance(static_cast<int64_t>(block.size()));
      a = b;
    }
  }
  progress.finish();
  return out;
}

std::vector<CorrespondenceSummary> summarize_pairs(const std::vector<PairRow>& rows,
                                                   double threshold) {
  if (!std::isfinite(threshold)) throw_input_error("pair threshold", "must be a finite number");
  std::vector<CorrespondenceSummary> out;
  for (const std::string& set : correspondence_groups()) {
    CorrespondenceSummary s;
    s.set = set;
    for (const PairRow& r : rows) {
      if (set != "all" && r.set != set) continue;
      ++s.n;
      const bool called = r.probability > threshold;
      const bool valid = r.label != 0;
      if (called && valid) ++s.tp;
      if (called && !valid) ++s.fp;
      if (!called && valid) ++s.fn;
      if (!called && !valid) ++s.tn;
    }
    s.precision = ratio(s.tp, s.tp + s.fp);
    s.recall = ratio(s.tp, s.tp + s.fn);
    s.accuracy = ratio(s.tp + s.tn, s.n);
    out.push_back(std::move(s));
  }
  return out;
}

void write_correspondence_experiment(const Experiment& e, const std::vector<PairRow>& rows,
                                     double threshold, const fs::path& dir, bool simulated,
                                     const std::string& provenance) {
  fs::create_directories(dir);
  io::CsvWriter pairs({"set", "kind", "label", "probability", "sequence", "frame"});
  for (const PairRow& r : rows)
    pairs.add_row({r.set, std::to_string(r.kind), std::to_string(r.label), cell(r.probability),
                   r.sequence, std::to_string(r.frame)});
  pairs.save(dir / "pairs.csv");

  const std::vector<CorrespondenceSummary> summary = summarize_pairs(rows, threshold);
  io::CsvWriter csv({"experiment", "metric", "set", "n", "tp", "fp", "fn", "tn", "precision",
                     "recall", "accuracy"});
  for (const auto& s : summary)
    csv.add_row({e.name, to_string(e.metric), s.set, std::to_string(s.n), std::to_string(s.tp),
                 std::to_string(s.fp), std::to_string(s.fn), std::to_string(s.tn),
                 cell(s.precision), cell(s.recall), cell(s.accuracy)});
  csv.save(dir / "summary.csv");

  std::string md = table_heading_markdown(e, simulated, provenance);
  char line[200];
  std::snprintf(line, sizeof line,
                "A pair is called valid when MAVNet's probability exceeds %g. Precision: the "
                "share of the pairs called valid that are valid;",
                threshold);
  md += std::string(line) + " recall: the share of the valid pairs that are called valid.\n\n";
  md += "| set | n | precision | recall | accuracy | study precision | study recall |\n";
  md += "|---|---:|---:|---:|---:|---:|---:|\n";
  for (const auto& s : summary) {
    const StudyValue* study = nullptr;
    for (const StudyValue& v : e.study)
      if (v.group == s.set && (e.methods.empty() || v.method == e.methods.front())) {
        study = &v;
        break;
      }
    md += "| " + s.set + " | " + std::to_string(s.n) + " | " + percent(s.precision) + " | " +
          percent(s.recall) + " | " + percent(s.accuracy) + " | " +
          (study ? percent(study->precision) : kDash) + " | " +
          (study ? percent(study->recall) : kDash) + " |\n";
  }
  write_text_file_atomic(dir / "table.md", md);
}

}  // namespace fbd::eval
