// The correspondence experiment: MAVNet's pairing precision and recall on a
// store's test pairs by set. Counts and expected values are recomputed here
// from the store (read with io::H5Store) and from the rows, never taken from
// the code under test.
#include <gtest/gtest.h>
#include <unistd.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <map>

#include "../support/temp_dir.h"
#include "../train/tiny_store.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/core/log.h"
#include "fbd/eval/correspondence_eval.h"
#include "fbd/eval/experiment.h"
#include "fbd/eval/methods.h"
#include "fbd/io/csv.h"
#include "fbd/io/h5_store.h"
#include "fbd/train/trainer.h"

namespace fbd::eval {
namespace {
namespace fs = std::filesystem;
using fbd::testing::TempDir;

// What the store says each test pair is, in store order: /pairs/test, then
// /multi/test, its set from the synthesized sequence's seq_similar.
struct StorePair {
  std::string set, sequence;
  int label, kind, frame;
};

std::vector<StorePair> store_pairs(const fs::path& store_file) {
  const io::H5Store s = io::H5Store::open_read(store_file);
  const auto ids = s.read_strings("/index/sequences");
  std::vector<StorePair> out;
  for (const std::string g : {"/pairs/test", "/multi/test"}) {
    if (!s.exists(g + "/label")) continue;
    const auto label = s.read<uint8_t>(g + "/label");
    const auto kind = s.read<int32_t>(g + "/kind");
    const auto frame = s.read<int32_t>(g + "/frame");
    const auto sequence = s.read<int32_t>(g + "/sequence");
    std::vector<int32_t> multi, similar;
    if (g == "/multi/test") {
      multi = s.read<int32_t>(g + "/multi_sequence");
      similar = s.read<int32_t>(g + "/seq_similar");
    }
    for (size_t i = 0; i < label.size(); ++i) {
      std::string set = "single";
      if (!multi.empty())
        set = similar.at(static_cast<size_t>(multi[i])) ? "multi_similar" : "multi_different";
      out.push_back({set, ids.at(static_cast<size_t>(sequence[i])), label[i], kind[i], frame[i]});
    }
  }
  return out;
}

// One pair's input cut from the store by hand: a single pair's image from
// its sequence's crops, a multi pair's own, the flow at 1/64 px.
std::pair<clip::PairInput, std::vector<float>> store_input(const fs::path& store_file,
                                                           const std::string& group, size_t row) {
  const io::H5Store s = io::H5Store::open_read(store_file);
  io::Dims fd, cd;
  const auto flow = s.read_rows<int16_t>(group + "/flow", row, 1, &fd);
  const auto audio = s.read_rows<float>(group + "/audio", row, 1);
  const int c = static_cast<int>(fd[1]);
  std::vector<uint8_t> rgb;
  if (group == "/pairs/test") {
    const auto ids = s.read_strings("/index/sequences");
    const auto sequence = s.read<int32_t>(group + "/sequence");
    const auto frame = s.read<int32_t>(group + "/frame");
    const auto crops =
        s.read<uint8_t>("/sequences/" + ids[static_cast<size_t>(sequence[row])] + "/frames_crop");
    const size_t px = static_cast<size_t>(c) * c * 3;
    rgb.assign(crops.begin() + static_cast<long>(frame[row] * px),
               crops.begin() + static_cast<long>((frame[row] + 1) * px));
  } else {
    rgb = s.read_rows<uint8_t>(group + "/rgb", row, 1);
  }
  clip::PairInput p;
  p.rgb = cv::Mat(c, c, CV_8UC3, rgb.data()).clone();
  cv::Mat stored(c, c, CV_16SC2, const_cast<int16_t*>(flow.data()));
  stored.convertTo(p.flow, CV_32FC2, 1.0 / 64.0);
  return {p, audio};
}

// Precision and recall recounted from the rows.
struct Counts {
  int n = 0, tp = 0, fp = 0, fn = 0, tn = 0;
};
Counts recount(const std::vector<PairRow>& rows, const std::string& set, double threshold) {
  Counts c;
  for (const auto& r : rows) {
    if (set != "all" && r.set != set) continue;
    ++c.n;
    const bool said = r.probability > threshold;
    (said ? (r.label ? c.tp : c.fp) : (r.label ? c.fn : c.tn)) += 1;
  }
  return c;
}

class CorrespondenceTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    log::set_level(log::Level::kWarn);
    root_ = new fs::path(fs::temp_directory_path() / ("fbd_corr_" + std::to_string(::getpid())));
    fs::remove_all(*root_);
    fs::create_directories(*root_);
    train::testing::write_tiny_store(*root_ / "store.h5");
    train::TrainConfig c;
    c.task = "mavnet";
    c.data = *root_ / "store.h5";
    c.out = *root_ / "mavnet";
    c.epochs = 1;
    c.batch_size = 8;
    c.val_share = 0.2;
    train::testing::use_tiny_networks(c);
    train::train(c);
    net_ = new infer::CorrespondenceNet(*root_ / "mavnet" / "model.pt");
    rows_ = new std::vector<PairRow>(score_test_pairs(*root_ / "store.h5", *net_));
  }
  static void TearDownTestSuite() {
    delete rows_;
    delete net_;
    if (!std::getenv("FBD_KEEP_TEST_FILES")) fs::remove_all(*root_);
    delete root_;
  }
  static fs::path store() { return *root_ / "store.h5"; }
  static fs::path* root_;
  static infer::CorrespondenceNet* net_;
  static std::vector<PairRow>* rows_;
};
fs::path* CorrespondenceTest::root_ = nullptr;
infer::CorrespondenceNet* CorrespondenceTest::net_ = nullptr;
std::vector<PairRow>* CorrespondenceTest::rows_ = nullptr;

TEST_F(CorrespondenceTest, OneRowPerTestPairOfEachSetInStoreOrder) {
  const std::vector<StorePair> expected = store_pairs(store());
  std::map<std::string, int> per_set;
  for (const auto& p : expected) ++per_set[p.set];
  // The tiny store holds every set; otherwise the test proves less.
  ASSERT_GT(per_set["single"], 0);
  ASSERT_GT(per_set["multi_similar"], 0);
  ASSERT_GT(per_set["multi_different"], 0);

  const std::vector<PairRow>& rows = *rows_;
  ASSERT_EQ(rows.size(), expected.size());
  for (size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].set, expected[i].set) << "row " << i;
    EXPECT_EQ(rows[i].sequence, expected[i].sequence) << "row " << i;
    EXPECT_EQ(rows[i].label, expected[i].label) << "row " << i;
    EXPECT_EQ(rows[i].kind, expected[i].kind) << "row " << i;
    EXPECT_EQ(rows[i].frame, expected[i].frame) << "row " << i;
    EXPECT_GE(rows[i].probability, 0.f);
    EXPECT_LE(rows[i].probability, 1.f);
  }
}

// The probability is the network's on the pair as the store holds it: a
// single pair's image is its sequence's frame, a multi pair's its own.
TEST_F(CorrespondenceTest, ProbabilitiesAreTheNetworksOnTheStoredPair) {
  const auto singles = io::H5Store::open_read(store()).dims("/pairs/test/label")[0];
  for (const auto& [group, row] :
       std::vector<std::pair<std::string, size_t>>{{"/pairs/test", 0},
                                                   {"/pairs/test", 3},
                                                   {"/pairs/test", singles - 1},
                                                   {"/multi/test", 2}}) {
    const auto [pair, audio] = store_input(store(), group, row);
    const float expected = net_->score({pair}, {audio}).front().pair_probability;
    const size_t index = group == "/pairs/test" ? row : singles + row;
    EXPECT_NEAR((*rows_)[index].probability, expected, 1e-5) << group << " row " << row;
  }
}

TEST_F(CorrespondenceTest, AtMostTheFirstPairsOfEachSet) {
  const std::vector<PairRow> few = score_test_pairs(store(), *net_, 1);
  ASSERT_EQ(few.size(), 3u);
  for (const auto& r : few) {
    auto first = std::find_if(rows_->begin(), rows_->end(),
                              [&](const PairRow& a) { return a.set == r.set; });
    ASSERT_NE(first, rows_->end());
    EXPECT_EQ(r.sequence, first->sequence);
    EXPECT_EQ(r.frame, first->frame);
    EXPECT_NEAR(r.probability, first->probability, 1e-5);
  }
  EXPECT_THROW(score_test_pairs(store(), *net_, -1), Error);
}

TEST_F(CorrespondenceTest, SummaryCountsMatchARecountOfTheRows) {
  // Thresholds that split the rows: the median probability and the usual 0.5.
  std::vector<float> p;
  for (const auto& r : *rows_) p.push_back(r.probability);
  std::sort(p.begin(), p.end());
  for (const double threshold : {0.5, static_cast<double>(p[p.size() / 2])}) {
    const auto summary = summarize_pairs(*rows_, threshold);
    ASSERT_EQ(summary.size(), 4u);
    EXPECT_EQ(summary[0].set, "single");
    EXPECT_EQ(summary[1].set, "multi_similar");
    EXPECT_EQ(summary[2].set, "multi_different");
    EXPECT_EQ(summary[3].set, "all");
    for (const auto& s : summary) {
      const Counts c = recount(*rows_, s.set, threshold);
      EXPECT_EQ(s.n, c.n) << s.set;
      EXPECT_EQ(s.tp, c.tp) << s.set;
      EXPECT_EQ(s.fp, c.fp) << s.set;
      EXPECT_EQ(s.fn, c.fn) << s.set;
      EXPECT_EQ(s.tn, c.tn) << s.set;
      if (c.tp + c.fp > 0) {
        EXPECT_DOUBLE_EQ(s.precision, double(c.tp) / (c.tp + c.fp)) << s.set;
      }
      if (c.tp + c.fn > 0) {
        EXPECT_DOUBLE_EQ(s.recall, double(c.tp) / (c.tp + c.fn)) << s.set;
      }
      EXPECT_DOUBLE_EQ(s.accuracy, double(c.tp + c.tn) / c.n) << s.set;
    }
    EXPECT_EQ(summary[3].n, static_cast<int>(rows_->size()));
  }
}

TEST_F(CorrespondenceTest, ThresholdZeroCallsEveryPairValidAndOneNone) {
  for (const auto& r : *rows_) ASSERT_GT(r.probability, 0.f) << "a probability of exactly 0";
  for (const auto& s : summarize_pairs(*rows_, 0.0)) {
    int valid = 0;
    for (const auto& r : *rows_) valid += (s.set == "all" || r.set == s.set) && r.label;
    ASSERT_GT(s.n, 0) << s.set;
    EXPECT_EQ(s.tp + s.fp, s.n) << s.set;
    EXPECT_EQ(s.tn + s.fn, 0) << s.set;
    EXPECT_DOUBLE_EQ(s.precision, double(valid) / s.n) << s.set;
    if (valid > 0) {
      EXPECT_DOUBLE_EQ(s.recall, 1.0) << s.set;
    }
  }
  for (const auto& s : summarize_pairs(*rows_, 1.0)) {
    EXPECT_EQ(s.tp + s.fp, 0) << s.set;
    EXPECT_TRUE(std::isnan(s.precision)) << s.set << ": nothing called valid";
    if (s.tp + s.fn > 0) {
      EXPECT_DOUBLE_EQ(s.recall, 0.0) << s.set;
    }
  }
}

// By hand, without the network: one of each outcome in single.
TEST(CorrespondenceSummary, CountsByHand) {
  const std::vector<PairRow> rows{
      {"single", 0, 1, 0.9f, "a", 1},        {"single", 1, 0, 0.7f, "a", 2},
      {"single", 0, 1, 0.2f, "a", 3},        {"single", 2, 0, 0.1f, "a", 4},
      {"multi_similar", 0, 1, 0.8f, "b", 1}, {"multi_similar", 1, 0, 0.6f, "b", 2}};
  const auto s = summarize_pairs(rows, 0.5);
  EXPECT_EQ(s[0].tp, 1);
  EXPECT_EQ(s[0].fp, 1);
  EXPECT_EQ(s[0].fn, 1);
  EXPECT_EQ(s[0].tn, 1);
  EXPECT_DOUBLE_EQ(s[0].precision, 0.5);
  EXPECT_DOUBLE_EQ(s[0].recall, 0.5);
  EXPECT_DOUBLE_EQ(s[1].precision, 0.5);
  EXPECT_DOUBLE_EQ(s[1].recall, 1.0);
  EXPECT_EQ(s[2].n, 0) << "multi_different has a row even without pairs";
  EXPECT_TRUE(std::isnan(s[2].accuracy));
  EXPECT_DOUBLE_EQ(s[3].precision, 2.0 / 4);
  EXPECT_DOUBLE_EQ(s[3].recall, 2.0 / 3);
  EXPECT_DOUBLE_EQ(s[3].accuracy, 3.0 / 6);
}

std::string percent_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100 * v);
  return buf;
}

TEST_F(CorrespondenceTest, WritesPairsSummaryAndTableWithTheStudysNumber) {
  const Experiment e =
      read_experiment(FBD_SOURCE_DIR "/experiments/correspondence.toml", method_names());
  ASSERT_EQ(e.metric, Metric::kCorrespondence);
  TempDir dir;
  const fs::path out = dir / "correspondence";
  write_correspondence_experiment(e, *rows_, 0.5, out, true, "store tiny.h5");

  const io::CsvTable pairs = io::CsvTable::read(out / "pairs.csv");
  EXPECT_EQ(pairs.header(),
            (std::vector<std::string>{"set", "kind", "label", "probability", "sequence", "frame"}));
  ASSERT_EQ(pairs.rows(), rows_->size());
  for (size_t i = 0; i < pairs.rows(); ++i) {
    const auto& r = (*rows_)[i];
    EXPECT_EQ(pairs.cell(i, "set"), r.set);
    EXPECT_EQ(pairs.cell(i, "sequence"), r.sequence);
    EXPECT_EQ(pairs.cell(i, "label"), std::to_string(r.label));
    EXPECT_EQ(pairs.cell(i, "kind"), std::to_string(r.kind));
    EXPECT_EQ(pairs.cell(i, "frame"), std::to_string(r.frame));
    float p = -1;
    const std::string& text = pairs.cell(i, "probability");
    std::from_chars(text.data(), text.data() + text.size(), p);
    EXPECT_EQ(p, r.probability) << "the probability's every bit: " << text;
  }

  const io::CsvTable summary = io::CsvTable::read(out / "summary.csv");
  EXPECT_EQ(summary.header(),
            (std::vector<std::string>{"experiment", "metric", "set", "n", "tp", "fp", "fn", "tn",
                                      "precision", "recall", "accuracy"}));
  ASSERT_EQ(summary.rows(), 4u);
  for (size_t i = 0; i < summary.rows(); ++i) {
    const std::string set = summary.cell(i, "set");
    const Counts c = recount(*rows_, set, 0.5);
    EXPECT_EQ(summary.cell(i, "experiment"), "correspondence");
    EXPECT_EQ(summary.cell(i, "metric"), "correspondence");
    EXPECT_EQ(summary.cell(i, "n"), std::to_string(c.n)) << set;
    EXPECT_EQ(summary.cell(i, "tp"), std::to_string(c.tp)) << set;
    EXPECT_EQ(summary.cell(i, "fn"), std::to_string(c.fn)) << set;
    if (c.tp + c.fp > 0) {
      EXPECT_DOUBLE_EQ(*summary.number(i, "precision"), double(c.tp) / (c.tp + c.fp)) << set;
    } else {
      EXPECT_EQ(summary.cell(i, "precision"), "") << set << ": undefined, so empty";
    }
  }

  const std::string md = read_text_file(out / "table.md");
  EXPECT_EQ(md.rfind("## Audio-visual correspondence (MAVNet) on the test pairs\n\n", 0), 0u) << md;
  EXPECT_NE(md.find("\nSimulated data (fbd-simulate); store tiny.h5.\n"), std::string::npos) << md;
  const Counts ms = recount(*rows_, "multi_similar", 0.5);
  const std::string dash = "\u2014";
  auto pct = [&](int num, int den) { return den > 0 ? percent_text(double(num) / den) : dash; };
  const std::string row = "| multi_similar | " + std::to_string(ms.n) + " | " +
                          pct(ms.tp, ms.tp + ms.fp) + " | " + pct(ms.tp, ms.tp + ms.fn) + " | " +
                          pct(ms.tp + ms.tn, ms.n) + " | 94.5 % | ";
  EXPECT_NE(md.find(row), std::string::npos) << row << "\n" << md;
  EXPECT_NE(md.find("| single | " + std::to_string(recount(*rows_, "single", 0.5).n) + " | "),
            std::string::npos)
      << md;

  write_correspondence_experiment(e, *rows_, 0.5, out, false, "phone set");
  const std::string real = read_text_file(out / "table.md");
  EXPECT_EQ(real.find("Simulated"), std::string::npos) << real;
  EXPECT_NE(real.find("\nphone set.\n"), std::string::npos) << real;
}

TEST_F(CorrespondenceTest, PlotScriptSmokeDrawsPrecisionAndRecall) {
  ASSERT_EQ(fbd::testing::run_quiet("/usr/bin/python3 -c 'import matplotlib, numpy'"), 0)
      << "/usr/bin/python3 has no matplotlib or numpy (scripts/install-deps.sh installs them)";
  Experiment e;
  e.name = "correspondence";
  e.title = "pairs";
  e.metric = Metric::kCorrespondence;
  e.methods = {kCorrespondenceMethod};
  TempDir dir;
  write_correspondence_experiment(e, *rows_, 0.5, dir.path(), true, "");
  const std::string cmd =
      "/usr/bin/python3 " FBD_SOURCE_DIR "/scripts/plot-eval.py --simulated " + dir.path().string();
  ASSERT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;
  EXPECT_EQ(read_text_file(dir / "precision_recall.png").substr(1, 3), "PNG");
}

// A store built without multi pairs has only single rows; one without test
// pairs is refused by name.
TEST_F(CorrespondenceTest, SinglesOnlyWithoutMultiPairsAndNoTestPairsIsAnError) {
  TempDir dir;
  train::testing::TinyStoreOptions o;
  o.multi = false;
  train::testing::write_tiny_store(dir / "store.h5", o);
  const auto singles = io::H5Store::open_read(dir / "store.h5").dims("/pairs/test/label")[0];
  const std::vector<PairRow> rows = score_test_pairs(dir / "store.h5", *net_);
  EXPECT_EQ(rows.size(), singles);
  for (const auto& r : rows) EXPECT_EQ(r.set, "single");
  {
    io::H5Store s = io::H5Store::update(dir / "store.h5");
    s.remove("/pairs/test");
    s.commit();
  }
  try {
    score_test_pairs(dir / "store.h5", *net_);
    FAIL() << "a store without test pairs was scored";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("store.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("/pairs/test"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace fbd::eval
