// The table half of eval: per_event.csv, experiment files, summaries and the
// Markdown table. Expected numbers are recomputed here by plain code (or by
// hand, as numpy would give them), never by calling the code under test.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <sstream>

#include "../support/temp_dir.h"
#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"
#include "fbd/eval/experiment.h"
#include "fbd/eval/per_event.h"
#include "fbd/eval/summary.h"

namespace fbd::eval {
namespace {

using fbd::testing::TempDir;

const std::vector<std::string> kKnown{"fbdepth", "mono", "sound-only"};

std::string error_of(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput) << e.what();
    return e.what();
  }
  return "";
}

std::filesystem::path write_file(const TempDir& dir, const std::string& name,
                                 const std::string& text) {
  const auto p = dir / name;
  std::ofstream(p) << text;
  return p;
}

EventRow make_row(std::string clip, int fps, std::string method, double distance_m,
                  std::optional<double> est_m) {
  EventRow r;
  r.clip_id = std::move(clip);
  r.sequence = "seq_" + r.clip_id;
  r.fps = fps;
  r.method = std::move(method);
  r.distance_m = distance_m;
  r.est_m = est_m;
  return r;
}

// ---- per_event.csv --------------------------------------------------------

TEST(EventRows, DerivedErrorsAreEmptyWithoutAnEstimate) {
  EventRow r = make_row("c", 240, "fbdepth", 20, 23);
  EXPECT_DOUBLE_EQ(*r.abs_err_m(), 3);
  EXPECT_DOUBLE_EQ(*r.abs_rel(), 0.15);
  EXPECT_FALSE(r.video_err_s());
  r.t_video_est_s = 1.25;
  EXPECT_FALSE(r.video_err_s());  // no truth
  r.t_video_true_s = 1.5;
  EXPECT_DOUBLE_EQ(*r.video_err_s(), -0.25);  // signed: est − truth
  r.est_m.reset();
  EXPECT_FALSE(r.abs_err_m());
  EXPECT_FALSE(r.abs_rel());
}

TEST(EventRows, CsvRoundTripKeepsQuotesCommasEmptyCellsAndEveryBit) {
  TempDir dir;
  std::vector<EventRow> rows;
  EventRow a = make_row("clip,1", 240, "fbdepth", 12.3, 0.1 + 0.2);
  a.object = "ball";
  a.material = "wood";
  a.motion = "drop";
  a.environment = "indoor \"hall\"";
  a.t_video_est_s = 1.0 / 3.0;
  a.t_video_true_s = 0.333333331;
  a.t_audio_est_s = 0.3691234567891;
  rows.push_back(a);
  EventRow b = make_row("clip2", 30, "mono", 7, std::nullopt);
  b.sequence = "";
  b.no_mask = true;
  b.reason = "mask stage: no object, \"box\" empty,\nsecond line";
  rows.push_back(b);

  const auto path = dir / "per_event.csv";
  write_event_rows(path, rows);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 1)
      << "the temporary file must be renamed, not left beside";
  const std::string text = read_text_file(path);
  EXPECT_EQ(text.substr(0, text.find('\n')),
            "clip_id,sequence,fps,object,material,motion,environment,distance_m,t_video_est_s,"
            "t_video_true_s,t_audio_est_s,est_m,abs_err_m,abs_rel,method,no_onset,no_mask,"
            "no_video_event,reason");
  EXPECT_NE(text.find("\"mask stage: no object, \"\"box\"\" empty,\nsecond line\""),
            std::string::npos);

  const auto back = read_event_rows(path);
  ASSERT_EQ(back.size(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    const auto& x = rows[i];
    const auto& y = back[i];
    EXPECT_EQ(y.clip_id, x.clip_id);
    EXPECT_EQ(y.sequence, x.sequence);
    EXPECT_EQ(y.fps, x.fps);
    EXPECT_EQ(y.object, x.object);
    EXPECT_EQ(y.material, x.material);
    EXPECT_EQ(y.motion, x.motion);
    EXPECT_EQ(y.environment, x.environment);
    EXPECT_EQ(y.distance_m, x.distance_m);
    EXPECT_EQ(y.t_video_est_s, x.t_video_est_s);  // exact: shortest round-trip text
    EXPECT_EQ(y.t_video_true_s, x.t_video_true_s);
    EXPECT_EQ(y.t_audio_est_s, x.t_audio_est_s);
    EXPECT_EQ(y.est_m, x.est_m);
    EXPECT_EQ(y.method, x.method);
    EXPECT_EQ(y.no_onset, x.no_onset);
    EXPECT_EQ(y.no_mask, x.no_mask);
    EXPECT_EQ(y.no_video_event, x.no_video_event);
    EXPECT_EQ(y.reason, x.reason);
  }
  EXPECT_FALSE(back[1].est_m);
  EXPECT_FALSE(back[1].t_video_est_s);
}

TEST(EventRows, ReadNamesTheFileForAMissingColumnOrABadValue) {
  TempDir dir;
  const auto path = dir / "per_event.csv";
  write_event_rows(path, {make_row("c", 60, "fbdepth", 5, 4.5)});
  std::string text = read_text_file(path);

  const auto no_method = write_file(dir, "no_method.csv", [&] {
    std::string t = text;
    t.replace(t.find("method"), 6, "methud");
    return t;
  }());
  const std::string e1 = error_of([&] { read_event_rows(no_method); });
  EXPECT_NE(e1.find(no_method.string()), std::string::npos) << e1;
  EXPECT_NE(e1.find("'method'"), std::string::npos) << e1;

  const auto bad_fps = write_file(dir, "bad_fps.csv", [&] {
    std::string t = text;
    t.replace(t.find(",60,"), 4, ",6x,");
    return t;
  }());
  const std::string e2 = error_of([&] { read_event_rows(bad_fps); });
  EXPECT_NE(e2.find(bad_fps.string()), std::string::npos) << e2;
  EXPECT_NE(e2.find("fps"), std::string::npos) << e2;
  EXPECT_NE(e2.find("line 2"), std::string::npos) << e2;

  const auto bad_flag = write_file(dir, "bad_flag.csv", [&] {
    std::string t = text;
    t.replace(t.rfind(",0,0,0,"), 7, ",0,2,0,");
    return t;
  }());
  const std::string e3 = error_of([&] { read_event_rows(bad_flag); });
  EXPECT_NE(e3.find("no_mask"), std::string::npos) << e3;
}

// ---- spread_of ------------------------------------------------------------

// Expected values are numpy.percentile(v, [25, 50, 75]) worked by hand:
// rank q·(n−1), linear between neighbours.
TEST(Spread, MatchesNumpyLinearPercentiles) {
  struct Case {
    std::vector<double> v;
    double p25, median, p75, mean;
  };
  const std::vector<Case> cases{
      {{4, 1, 3, 2}, 1.75, 2.5, 3.25, 2.5},
      {{3, 1, 2}, 1.5, 2, 2.5, 2},
      {{5}, 5, 5, 5, 5},
      {{0, 10}, 2.5, 5, 7.5, 5},
      {{1, 1, 100}, 1, 1, 50.5, 34},
      {{10, 9, 8, 7, 6, 5, 4, 3, 2, 1}, 3.25, 5.5, 7.75, 5.5},
      {{0.5, 2.5, 1.0, 8.0, 4.0}, 1.0, 2.5, 4.0, 3.2},
  };
  for (const auto& c : cases) {
    const Spread s = spread_of(c.v);
    EXPECT_EQ(s.n, static_cast<int>(c.v.size()));
    EXPECT_NEAR(s.p25, c.p25, 1e-12);
    EXPECT_NEAR(s.median, c.median, 1e-12);
    EXPECT_NEAR(s.p75, c.p75, 1e-12);
    EXPECT_NEAR(s.mean, c.mean, 1e-12);
  }
  EXPECT_EQ(spread_of({}).n, 0);
}

// ---- experiment files -----------------------------------------------------

TEST(ExperimentFile, ReadsKeysDefaultsAndStudyValues) {
  TempDir dir;
  const auto path = write_file(dir, "fps_table.toml", R"(
methods = ["fbdepth", "mono"]
group_by = "fps"
fps = [30, 240, 60]
[[study]]
method = "fbdepth"
group = "240"
median_m = 1          # an integer is a number too
median_rel = 0.047
note = "Fig. 12"
)");
  const Experiment e = read_experiment(path, kKnown);
  EXPECT_EQ(e.name, "fps_table");
  EXPECT_EQ(e.title, "fps_table");
  EXPECT_EQ(e.methods, (std::vector<std::string>{"fbdepth", "mono"}));
  EXPECT_EQ(e.group_by, GroupBy::kFps);
  EXPECT_EQ(e.metric, Metric::kDepth);
  EXPECT_EQ(e.fps, (std::vector<int>{30, 240, 60}));
  ASSERT_EQ(e.study.size(), 1u);
  EXPECT_EQ(e.study[0].median_m, 1.0);
  EXPECT_EQ(e.study[0].median_rel, 0.047);
  EXPECT_FALSE(e.study[0].mean_m);
  EXPECT_EQ(e.study[0].note, "Fig. 12");
}

// The correspondence metric's groups are the pair sets; it scores MAVNet,
// so the one method with it, and needs no grouping.
TEST(ExperimentFile, CorrespondenceGroupsByPairSetWithoutAGroupBy) {
  TempDir dir;
  const auto path = write_file(dir, "pairs.toml", R"(
methods = ["fbdepth"]
metric = "correspondence"
[[study]]
method = "fbdepth"
group = "multi_similar"
precision = 0.945
[[study]]
method = "fbdepth"
group = "all"
recall = 1
)");
  const Experiment e = read_experiment(path, kKnown);
  EXPECT_EQ(e.metric, Metric::kCorrespondence);
  EXPECT_EQ(to_string(e.metric), "correspondence");
  EXPECT_EQ(parse_metric("correspondence"), Metric::kCorrespondence);
  EXPECT_EQ(e.group_by, GroupBy::kAll) << "defaults to all for this metric, not fps";
  ASSERT_EQ(e.study.size(), 2u);
  EXPECT_EQ(e.study[0].group, "multi_similar");
  EXPECT_EQ(e.study[0].precision, 0.945);
  EXPECT_FALSE(e.study[0].recall);
  EXPECT_EQ(e.study[1].recall, 1.0);
  EXPECT_EQ(correspondence_groups(),
            (std::vector<std::string>{"single", "multi_similar", "multi_different", "all"}));

  // Every set is a group, and group_by = "all" may be written out.
  std::string text = "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\ngroup_by = \"all\"\n";
  for (const auto& g : correspondence_groups())
    text += "[[study]]\nmethod = \"fbdepth\"\ngroup = \"" + g + "\"\nprecision = 0.5\n";
  const Experiment all = read_experiment(write_file(dir, "all.toml", text), kKnown);
  EXPECT_EQ(all.group_by, GroupBy::kAll);
  EXPECT_EQ(all.study.size(), correspondence_groups().size());

  // The other metrics keep their fps default and know no pair sets.
  const auto depth = write_file(dir, "depth.toml",
                                "methods = [\"fbdepth\"]\n[[study]]\nmethod = \"fbdepth\"\n"
                                "group = \"single\"\nmedian_m = 1\n");
  EXPECT_NE(error_of([&] { read_experiment(depth, kKnown); }).find("'single'"), std::string::npos);
  EXPECT_EQ(
      read_experiment(write_file(dir, "plain.toml", "methods = [\"mono\"]\n"), kKnown).group_by,
      GroupBy::kFps);
}

struct BadFile {
  std::string name, toml, must_name, also;
};

// Keeps ctest's test names readable (gtest would print the struct's bytes).
void PrintTo(const BadFile& b, std::ostream* os) {
  *os << b.name;
}

class ExperimentErrors : public ::testing::TestWithParam<BadFile> {};

TEST_P(ExperimentErrors, NameTheFileAndTheOffendingKeyOrValue) {
  TempDir dir;
  const auto& p = GetParam();
  const auto path = write_file(dir, p.name + ".toml", p.toml);
  const std::string msg = error_of([&] { read_experiment(path, kKnown); });
  ASSERT_FALSE(msg.empty()) << "no error for " << p.name;
  EXPECT_EQ(msg.rfind(path.string() + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find(p.must_name), std::string::npos) << msg;
  EXPECT_NE(msg.find(p.also), std::string::npos) << msg;
}

INSTANTIATE_TEST_SUITE_P(
    Cases, ExperimentErrors,
    ::testing::Values(
        BadFile{"top_key", "methods = [\"fbdepth\"]\ngrup_by = \"fps\"\n", "unknown key 'grup_by'",
                ""},
        BadFile{"study_key",
                "methods = [\"fbdepth\"]\n[[study]]\nmethod = \"fbdepth\"\ngroup = \"240\"\n"
                "grop = \"x\"\n",
                "unknown key 'grop'", "[[study]]"},
        BadFile{"method", "methods = [\"fbdepth\", \"lidar-magic\"]\n", "'lidar-magic'",
                "fbdepth, mono, sound-only"},
        BadFile{"group_by", "methods = [\"fbdepth\"]\ngroup_by = \"colour\"\n", "'colour'",
                "material"},
        BadFile{"metric", "methods = [\"fbdepth\"]\nmetric = \"rmse\"\n", "'rmse'", "video_time"},
        BadFile{"fps_group",
                "methods = [\"fbdepth\"]\nfps = [30, 240]\n[[study]]\nmethod = \"fbdepth\"\n"
                "group = \"90\"\n",
                "'90'", "30, 240"},
        BadFile{"band_group",
                "methods = [\"fbdepth\"]\ngroup_by = \"distance\"\ndistance_bands_m = [10, 30]\n"
                "[[study]]\nmethod = \"fbdepth\"\ngroup = \"5\xe2\x80\x93"
                "10 m\"\n",
                "'5\xe2\x80\x93"
                "10 m'",
                "10\xe2\x80\x93"
                "30 m"},
        BadFile{"study_method",
                "methods = [\"fbdepth\"]\n[[study]]\nmethod = \"mono\"\ngroup = \"240\"\n",
                "'mono'", "not among methods"},
        BadFile{"all_group",
                "methods = [\"fbdepth\"]\ngroup_by = \"all\"\n[[study]]\nmethod = \"fbdepth\"\n"
                "group = \"240\"\n",
                "'240'", "all"},
        BadFile{"bands", "methods = [\"fbdepth\"]\ndistance_bands_m = [30, 10]\n",
                "distance_bands_m", "increasing"},
        BadFile{"no_methods", "group_by = \"fps\"\n", "methods", ""},
        BadFile{"corr_group_by",
                "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\ngroup_by = \"fps\"\n",
                "group_by 'fps'", "must be \"all\""},
        BadFile{"corr_methods", "methods = [\"fbdepth\", \"mono\"]\nmetric = \"correspondence\"\n",
                "methods must be [\"fbdepth\"]", "fbdepth, mono"},
        BadFile{"corr_other_method", "methods = [\"mono\"]\nmetric = \"correspondence\"\n",
                "scores MAVNet", "not [mono]"},
        BadFile{"corr_study_group",
                "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\n[[study]]\n"
                "method = \"fbdepth\"\ngroup = \"240\"\nprecision = 0.9\n",
                "'240'", "single, multi_similar, multi_different, all"},
        BadFile{"corr_fps", "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\nfps = [240]\n",
                "fps", "no frame rate"},
        BadFile{"corr_study_metres",
                "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\n[[study]]\n"
                "method = \"fbdepth\"\ngroup = \"single\"\nmedian_m = 0.9\n",
                "median_m", "only the study's precision and recall"},
        BadFile{"percent_not_ratio",
                "methods = [\"fbdepth\"]\nmetric = \"correspondence\"\n[[study]]\n"
                "method = \"fbdepth\"\ngroup = \"multi_similar\"\nprecision = 94.5\n",
                "precision must be a ratio", "0.945"},
        BadFile{"syntax", "methods = [\"fbdepth\"\n", "malformed", ""}),
    [](const auto& info) { return info.param.name; });

// ---- groups ---------------------------------------------------------------

TEST(Groups, DistanceBandsPutAnEdgeInTheBandAboveIt) {
  Experiment e;
  e.group_by = GroupBy::kDistance;
  e.distance_bands_m = {10, 30};
  auto label = [&](double d) { return group_label(e, make_row("c", 240, "fbdepth", d, 1)); };
  EXPECT_EQ(label(0.5), "< 10 m");
  EXPECT_EQ(label(9.999), "< 10 m");
  EXPECT_EQ(label(10.0), "10\u201330 m");
  EXPECT_EQ(label(29.99), "10\u201330 m");
  EXPECT_EQ(label(30.0), "\u2265 30 m");
  e.distance_bands_m = {2.5};
  EXPECT_EQ(label(2.5), "\u2265 2.5 m");

  // Table order is band order, whatever order the rows come in; bands
  // without rows are left out.
  e.distance_bands_m = {10, 30};
  const std::vector<EventRow> rows{make_row("a", 240, "m", 40, 1), make_row("b", 240, "m", 3, 1),
                                   make_row("c", 240, "m", 45, 1)};
  EXPECT_EQ(group_order(e, rows), (std::vector<std::string>{"< 10 m", "\u2265 30 m"}));
}

TEST(Groups, FpsDescendingWithEveryTestedRateAndOthersInOrderMet) {
  Experiment e;
  e.group_by = GroupBy::kFps;
  const std::vector<EventRow> rows{make_row("a", 60, "m", 5, 1), make_row("b", 240, "m", 5, 1),
                                   make_row("c", 30, "m", 5, 1)};
  EXPECT_EQ(group_order(e, rows), (std::vector<std::string>{"240", "60", "30"}));
  e.fps = {30, 120, 240};  // 60 is not tested; 120 has no rows but is tested
  EXPECT_EQ(group_order(e, rows), (std::vector<std::string>{"240", "120", "30"}));

  e.group_by = GroupBy::kMaterial;
  std::vector<EventRow> m = rows;
  m[0].material = "metal";
  m[1].material = "wood";
  m[2].material = "metal";
  EXPECT_EQ(group_order(e, m), (std::vector<std::string>{"metal", "wood"}));
  e.group_by = GroupBy::kAll;
  EXPECT_EQ(group_order(e, m), (std::vector<std::string>{"all"}));
}

// ---- summarize ------------------------------------------------------------

double plain_median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : (v[n / 2 - 1] + v[n / 2]) / 2;
}

std::vector<EventRow> random_rows(unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const std::vector<std::string> methods{"fbdepth", "mono", "sound-only"};  // last not tested
  const std::vector<std::string> materials{"wood", "metal", "plastic"};
  const std::vector<int> rates{240, 120, 60, 30, 15};  // 15 not tested
  std::vector<EventRow> rows;
  for (int clip = 0; clip < 40; ++clip) {
    const double d = 1 + 40 * u(rng);
    const double t_true = 1 + u(rng);
    const std::string material = materials[rng() % materials.size()];
    for (const auto& method : methods) {
      for (int fps : rates) {
        if (u(rng) < 0.1) continue;  // not every event at every rate
        std::optional<double> est;
        if (u(rng) > 0.2) est = d * (1 + 0.3 * (u(rng) - 0.5));
        EventRow r = make_row("clip" + std::to_string(clip), fps, method, d, est);
        r.material = material;
        r.t_video_true_s = t_true;
        if (u(rng) > 0.15) r.t_video_est_s = t_true + (u(rng) - 0.5) * 2.0 / fps;
        r.no_mask = !est;
        rows.push_back(r);
      }
    }
  }
  return rows;
}

struct Expected {
  int events = 0, failed = 0;
  std::vector<double> err, rel, video_ms, vs240_ms;
};

TEST(Summarize, MatchesAnIndependentRecountOfRandomRows) {
  const auto rows = random_rows(20240607);
  for (const Metric metric : {Metric::kDepth, Metric::kVideoTime}) {
    for (const GroupBy by : {GroupBy::kFps, GroupBy::kMaterial}) {
      Experiment e;
      e.name = "random";
      e.methods = {"mono", "fbdepth"};
      e.fps = {240, 60, 30, 120};
      e.group_by = by;
      e.metric = metric;

      std::map<std::string, double> ref240;
      for (const auto& r : rows)
        if (r.fps == 240 && r.t_video_est_s) ref240[r.clip_id + "|" + r.method] = *r.t_video_est_s;
      std::map<std::pair<std::string, std::string>, Expected> want;
      for (const auto& r : rows) {
        if (r.method == "sound-only" || r.fps == 15) continue;
        const std::string g = by == GroupBy::kFps ? std::to_string(r.fps) : r.material;
        Expected& x = want[{g, r.method}];
        ++x.events;
        const bool has = metric == Metric::kDepth ? bool(r.est_m) : bool(r.t_video_est_s);
        if (!has) ++x.failed;
        if (r.est_m) {
          x.err.push_back(std::fabs(*r.est_m - r.distance_m));
          x.rel.push_back(std::fabs(*r.est_m - r.distance_m) / r.distance_m);
        }
        if (r.t_video_est_s) {
          x.video_ms.push_back(std::fabs(*r.t_video_est_s - *r.t_video_true_s) * 1000);
          const auto ref = ref240.find(r.clip_id + "|" + r.method);
          if (r.fps != 240 && ref != ref240.end())
            x.vs240_ms.push_back(std::fabs(*r.t_video_est_s - ref->second) * 1000);
        }
      }

      const auto summary = summarize(e, rows);
      ASSERT_EQ(summary.size(), want.size());
      // Groups in table order, methods in the experiment's order inside each.
      if (by == GroupBy::kFps) {
        const std::vector<std::string> groups{"240", "120", "60", "30"};
        for (size_t i = 0; i < summary.size(); ++i) {
          EXPECT_EQ(summary[i].group, groups[i / 2]);
          EXPECT_EQ(summary[i].method, e.methods[i % 2]);
        }
      }
      for (const auto& s : summary) {
        SCOPED_TRACE(s.group + "/" + s.method);
        const auto it = want.find({s.group, s.method});
        ASSERT_NE(it, want.end());
        const Expected& x = it->second;
        EXPECT_EQ(s.events, x.events);
        EXPECT_EQ(s.failed, x.failed);
        ASSERT_EQ(s.abs_err_m.n, static_cast<int>(x.err.size()));
        ASSERT_GT(x.err.size(), 1u);
        EXPECT_NEAR(s.abs_err_m.median, plain_median(x.err), 1e-12);
        double sum = 0;
        for (double v : x.err) sum += v;
        EXPECT_NEAR(s.abs_err_m.mean, sum / x.err.size(), 1e-12);
        EXPECT_LE(s.abs_err_m.p25, s.abs_err_m.median);
        EXPECT_GE(s.abs_err_m.p75, s.abs_err_m.median);
        EXPECT_NEAR(s.abs_rel.median, plain_median(x.rel), 1e-12);
        ASSERT_EQ(s.video_err_ms.n, static_cast<int>(x.video_ms.size()));
        EXPECT_NEAR(s.video_err_ms.median, plain_median(x.video_ms), 1e-9);
        ASSERT_EQ(s.video_vs_240_ms.n, static_cast<int>(x.vs240_ms.size()));
        if (!x.vs240_ms.empty()) {
          EXPECT_NEAR(s.video_vs_240_ms.median, plain_median(x.vs240_ms), 1e-9);
        }
        if (s.group == "240") {
          EXPECT_EQ(s.video_vs_240_ms.n, 0);
        }
      }
    }
  }
}

TEST(Summarize, ARateWithoutRowsGetsAnEmptyRow) {
  Experiment e;
  e.methods = {"fbdepth"};
  e.fps = {240, 30};
  const auto summary = summarize(e, {make_row("a", 240, "fbdepth", 10, 11)});
  ASSERT_EQ(summary.size(), 2u);
  EXPECT_EQ(summary[1].group, "30");
  EXPECT_EQ(summary[1].events, 0);
  EXPECT_EQ(summary[1].abs_err_m.n, 0);
}

// ---- summary.csv and table.md ---------------------------------------------

TEST(SummaryCsv, HasEveryColumnAndEmptyCellsWithoutEstimates) {
  TempDir dir;
  Experiment e;
  e.name = "exp";
  e.methods = {"fbdepth", "mono"};
  const std::vector<EventRow> rows{make_row("a", 240, "fbdepth", 10, 11),
                                   make_row("b", 240, "fbdepth", 20, 18),
                                   make_row("a", 240, "mono", 10, std::nullopt)};
  write_summary_csv(dir / "summary.csv", e, summarize(e, rows));
  std::istringstream in(read_text_file(dir / "summary.csv"));
  std::string header, first, second;
  std::getline(in, header);
  std::getline(in, first);
  std::getline(in, second);
  EXPECT_EQ(header,
            "experiment,metric,method,group,events,failed,n,median_m,p25_m,p75_m,mean_m,"
            "median_rel,p25_rel,p75_rel,mean_rel,video_n,video_median_ms,video_p25_ms,"
            "video_p75_ms,vs240_n,vs240_median_ms");
  EXPECT_EQ(first, "exp,depth,fbdepth,240,2,0,2,1.5,1.25,1.75,1.5,0.1,0.1,0.1,0.1,0,,,,0,");
  EXPECT_EQ(second, "exp,depth,mono,240,1,1,0,,,,,,,,,0,,,,0,");
}

TEST(SummaryMarkdown, PutsTheStudyValueInOurRowAndSaysTheDataAreSimulated) {
  Experiment e;
  e.title = "Depth per frame rate";
  e.methods = {"fbdepth", "mono"};
  e.fps = {240, 30};
  e.study.push_back({"fbdepth", "30", 0.87, {}, {}, {}, 0.093, {}, {}, {}, {}, "Fig. 12"});
  const std::vector<EventRow> rows{
      make_row("a", 240, "fbdepth", 10, 10.5), make_row("b", 240, "fbdepth", 20, 21),
      make_row("a", 30, "fbdepth", 10, 12), make_row("a", 30, "mono", 10, std::nullopt)};
  const std::string md = summary_table_markdown(e, summarize(e, rows), true, "store demo.h5");
  EXPECT_EQ(md.rfind("## Depth per frame rate\n", 0), 0u) << md;
  EXPECT_NE(md.find("\nSimulated data (fbd-simulate); store demo.h5.\n"), std::string::npos) << md;
  EXPECT_NE(
      md.find("| 30 | fbdepth | 1 (0) | 2.00 | 2.00\u20132.00 | 2.00 | 20.0 % | 0.87 | 9.3 % |"),
      std::string::npos)
      << md;
  EXPECT_NE(
      md.find("| 240 | fbdepth | 2 (0) | 0.75 | 0.62\u20130.88 | 0.75 | 5.0 % | \u2014 | \u2014 |"),
      std::string::npos)
      << md;
  EXPECT_NE(md.find("| 30 | mono | 0 (1) | \u2014 |"), std::string::npos) << md;

  const std::string real = summary_table_markdown(e, summarize(e, rows), false, "phone set");
  EXPECT_EQ(real.find("Simulated"), std::string::npos);
  EXPECT_NE(real.find("\nphone set.\n"), std::string::npos);
}

TEST(SummaryMarkdown, VideoTimingShowsTheFramePeriodOverTheError) {
  Experiment e;
  e.metric = Metric::kVideoTime;
  e.methods = {"fbdepth"};
  e.fps = {240, 60, 30};
  e.study.push_back({"fbdepth", "60", {}, {}, {}, {}, {}, {}, 4.2, {}, {}, ""});
  std::vector<EventRow> rows;
  auto add = [&](int fps, double t_est) {
    EventRow r = make_row("a", fps, "fbdepth", 10, std::nullopt);
    r.t_video_true_s = 1.0;
    r.t_video_est_s = t_est;
    rows.push_back(r);
  };
  add(240, 1.001);  // 1 ms from truth
  add(60, 1.005);   // 4 ms from the 240 fps estimate
  add(30, 1.009);   // 8 ms from it
  const std::string md = summary_table_markdown(e, summarize(e, rows), false, "");
  EXPECT_NE(md.find("| 60 | fbdepth | 1 (0) | 5.0 | 5.0\u20135.0 | 4.0 | 4.2\u00d7 | 4.2 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 30 | fbdepth | 1 (0) | 9.0 | 9.0\u20139.0 | 8.0 | 4.2\u00d7 | \u2014 |"),
            std::string::npos)
      << md;
  EXPECT_NE(md.find("| 240 | fbdepth | 1 (0) | 1.0 | 1.0\u20131.0 | \u2014 | \u2014 | \u2014 |"),
            std::string::npos)
      << md;
}

// ---- plot script ----------------------------------------------------------

// Smoke test: the plots are looked at, not asserted; this checks only that
// the script runs on the writers' files, including a method without estimates.
TEST(PlotScript, SmokeWritesBothPngs) {
  // scripts/install-deps.sh installs them: their absence is a failure, not a skip.
  ASSERT_EQ(fbd::testing::run_quiet("/usr/bin/python3 -c 'import matplotlib, numpy'"), 0)
      << "/usr/bin/python3 has no matplotlib or numpy (scripts/install-deps.sh installs them)";
  TempDir dir;
  for (const Metric metric : {Metric::kDepth, Metric::kVideoTime}) {
    Experiment e;
    e.name = "plot";
    e.metric = metric;
    e.methods = {"fbdepth", "mono", "sound-only"};
    auto rows = random_rows(3);
    for (auto& r : rows)
      if (r.method == "sound-only") r.est_m.reset(), r.t_video_est_s.reset();
    write_event_rows(dir / "per_event.csv", rows);
    write_summary_csv(dir / "summary.csv", e, summarize(e, rows));
    std::filesystem::remove(dir / "errors.png");
    std::filesystem::remove(dir / "cdf.png");
    const std::string cmd = "/usr/bin/python3 " FBD_SOURCE_DIR
                            "/scripts/plot-eval.py --simulated " +
                            dir.path().string();
    ASSERT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;
    for (const char* png : {"errors.png", "cdf.png"}) {
      const auto p = dir / png;
      ASSERT_TRUE(std::filesystem::exists(p)) << png;
      EXPECT_EQ(read_text_file(p).substr(1, 3), "PNG");
    }
  }
}

}  // namespace
}  // namespace fbd::eval
