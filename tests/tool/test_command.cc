#include "fbd/tool/command.h"
#include "fbd/tool/field_options.h"

#include <gtest/gtest.h>

#include <fstream>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/core/threads.h"

namespace fbd::tool {
namespace {

using fbd::testing::TempDir;

struct Fixture {
  Command cmd{"fbd-test", "test command"};
  int seed = 1;
  std::string profile = "quick";
  Fixture() {
    cmd.app().add_option("--seed", seed, "Seed");
    cmd.app().add_option("--profile", profile, "Profile");
  }
  int parse(std::vector<const char*> args) {
    args.insert(args.begin(), "fbd-test");
    return cmd.parse(static_cast<int>(args.size()), args.data());
  }
};

TEST(Command, FlagsOverrideConfigValues) {
  TempDir dir;
  const auto cfg = (dir / "c.toml").string();
  std::ofstream(cfg) << "# defaults for a run\nseed = 5\nprofile = \"tiny\"\nthreads = 1\n";
  {
    Fixture f;
    EXPECT_EQ(f.parse({"--config", cfg.c_str()}), -1);
    EXPECT_EQ(f.seed, 5);
    EXPECT_EQ(f.profile, "tiny");
    EXPECT_EQ(f.cmd.common().threads, 1);
  }
  {
    Fixture f;
    EXPECT_EQ(f.parse({"--config", cfg.c_str(), "--seed", "9"}), -1);
    EXPECT_EQ(f.seed, 9);
    EXPECT_EQ(f.profile, "tiny");
  }
  {
    Fixture f;
    EXPECT_EQ(f.parse({}), -1);
    EXPECT_EQ(f.seed, 1);
  }
}

TEST(Command, UnknownConfigKeysAndBadValuesAreUsageErrors) {
  TempDir dir;
  const auto cfg = (dir / "c.toml").string();
  std::ofstream(cfg) << "sede = 5\n";
  Fixture f;
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(f.parse({"--config", cfg.c_str()}), 2);
  Fixture g;
  EXPECT_EQ(g.parse({"--seed", "many"}), 2);
  Fixture h;
  EXPECT_EQ(h.parse({"--config", (dir / "missing.toml").string().c_str()}), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("error: "), std::string::npos);
  EXPECT_NE(err.find("sede"), std::string::npos) << err;
}

TEST(Command, HelpListsEveryOptionWithDefaults) {
  Fixture f;
  const std::string help = f.cmd.app().help();
  for (const char* opt : {"--seed", "--profile", "--threads", "--config", "--verbose", "--quiet", "--version"})
    EXPECT_NE(help.find(opt), std::string::npos) << opt;
  EXPECT_NE(help.find("quick"), std::string::npos) << "default value not shown:\n" << help;
  ::testing::internal::CaptureStdout();
  EXPECT_EQ(f.parse({"--version"}), 0);
  const std::string version = ::testing::internal::GetCapturedStdout();
  EXPECT_NE(version.find("LibTorch"), std::string::npos);
  EXPECT_NE(version.find("OpenCV"), std::string::npos);
  EXPECT_NE(version.find("FFmpeg"), std::string::npos);
}

TEST(Command, MapsErrorsToExitCodesWithoutStackTraces) {
  auto run = [](const std::function<void()>& body) {
    Fixture f;
    const char* argv[] = {"fbd-test", "--threads", "1"};
    return f.cmd.run(3, argv, body);
  };
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(run([] { throw_input_error("clips/a.mov", "no audio stream"); }), 2);
  EXPECT_EQ(run([] { throw_internal_error("encoder", "failed"); }), 1);
  EXPECT_EQ(run([] { throw std::runtime_error("boom"); }), 1);
  EXPECT_EQ(run([] { EXPECT_EQ(num_threads(), 1); }), 0);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("error: clips/a.mov: no audio stream\n"), std::string::npos) << err;
  EXPECT_NE(err.find("error: encoder: failed\n"), std::string::npos) << err;
  set_num_threads(0);
}

}  // namespace
}  // namespace fbd::tool

namespace fbd::tool {
namespace {

struct Flags {
  bool blur = true;
  bool keep_going = false;
  int count = 3;
};

TEST(FieldOptions, BooleansAreFlagsAndOnlyGivenFieldsOverrideTheBase) {
  ::fbd::testing::TempDir dir;
  auto run = [&](std::vector<const char*> args, Flags base) {
    Command cmd("fbd-test", "test");
    FieldOptions<Flags> fields(cmd.app(), Flags{}, [](auto v) {
      v("blur", &Flags::blur, "Blur");
      v("keep_going", &Flags::keep_going, "Keep going");
      v("count", &Flags::count, "Count");
    });
    args.insert(args.begin(), "fbd-test");
    EXPECT_EQ(cmd.parse(static_cast<int>(args.size()), args.data()), -1);
    return fields.apply(base);
  };
  Flags base;
  base.count = 9;  // a profile's value
  Flags f = run({"--keep-going", "--blur=false"}, base);
  EXPECT_TRUE(f.keep_going);
  EXPECT_FALSE(f.blur);
  EXPECT_EQ(f.count, 9) << "an option not given must keep the profile's value";
  const auto cfg = (dir / "c.toml").string();
  std::ofstream(cfg) << "blur = false\ncount = 4\n";
  f = run({"--config", cfg.c_str()}, base);
  EXPECT_FALSE(f.blur);
  EXPECT_EQ(f.count, 4);
  f = run({"--config", cfg.c_str(), "--count", "5"}, base);
  EXPECT_EQ(f.count, 5);
}

}  // namespace
}  // namespace fbd::tool

namespace fbd::tool {
namespace {

struct Seeded {
  uint64_t seed = 1;
};

// CLI11 reads "-1" into an unsigned field as 2^64-1 without a word; a seed
// or count from a field table is refused instead, with a short message, and
// so is a negative --threads.
TEST(FieldOptions, NegativeValuesOfUnsignedFieldsAreUsageErrors) {
  auto parse = [](std::vector<const char*> args, uint64_t* seed = nullptr) {
    Command cmd("fbd-test", "test");
    FieldOptions<Seeded> fields(cmd.app(), Seeded{},
                                [](auto v) { v("seed", &Seeded::seed, "Seed"); });
    args.insert(args.begin(), "fbd-test");
    const int code = cmd.parse(static_cast<int>(args.size()), args.data());
    if (seed) *seed = fields.apply(Seeded{}).seed;
    return code;
  };
  uint64_t seed = 0;
  EXPECT_EQ(parse({"--seed", "7"}, &seed), -1);
  EXPECT_EQ(seed, 7u);
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(parse({"--seed", "-1"}), 2);
  EXPECT_EQ(parse({"--threads", "-1"}), 2);
  const std::string err = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(err.find("--seed: must not be negative, got -1"), std::string::npos) << err;
  EXPECT_NE(err.find("--threads: must not be negative, got -1"), std::string::npos) << err;
  EXPECT_LT(err.size(), 300u) << "no 300-digit bound: " << err;
}

}  // namespace
}  // namespace fbd::tool
