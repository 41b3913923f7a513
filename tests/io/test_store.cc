#include <gtest/gtest.h>

#include <sys/resource.h>

#include <algorithm>

#include <chrono>
#include <cmath>
#include <csignal>
#include <fstream>
#include <iterator>
#include <thread>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"
#include "fbd/io/h5_store.h"

namespace fbd::io {
namespace {

using fbd::testing::TempDir;

TEST(H5Store, RoundTripsTypedDatasetsAttributesAndEnums) {
  TempDir dir;
  const auto path = dir / "store.h5";
  {
    H5Store s = H5Store::create(path);
    std::vector<float> audio(4800);
    for (size_t i = 0; i < audio.size(); ++i) audio[i] = std::sin(0.01f * i);
    s.write("/sequences/clip0/audio", audio, {4800});
    std::vector<uint8_t> frames(3 * 8 * 8 * 3);
    for (size_t i = 0; i < frames.size(); ++i) frames[i] = static_cast<uint8_t>(i);
    s.write("/sequences/clip0/frames", frames, {3, 8, 8, 3});
    s.write<double>("/sequences/clip0/t_video_s", {0.0, 1 / 240.0, 2 / 240.0}, {3});
    s.write<int16_t>("/sequences/clip0/flow", {-32768, -1, 0, 1, 32767, 123}, {3, 2});
    s.write_strings("/sequences/clip0/labels", {"wood", "métal", ""});
    s.set_attr("/", "schema_version", int64_t{3});
    s.set_attr("/sequences/clip0", "distance_m", 12.5);
    s.set_attr("/sequences/clip0", "object", std::string("basketball"));
    s.set_enum_attr("/sequences/clip0", "split", "test", {"train", "test"});
    EXPECT_THROW(s.set_enum_attr("/sequences/clip0", "split", "val", {"train", "test"}), Error);
    s.commit();
  }
  H5Store r = H5Store::open_read(path);
  Dims dims;
  const auto audio = r.read<float>("/sequences/clip0/audio", &dims);
  ASSERT_EQ(dims, (Dims{4800}));
  EXPECT_FLOAT_EQ(audio[1234], std::sin(0.01f * 1234));
  const auto frames = r.read<uint8_t>("/sequences/clip0/frames", &dims);
  EXPECT_EQ(dims, (Dims{3, 8, 8, 3}));
  EXPECT_EQ(frames[500], static_cast<uint8_t>(500));
  // Rows of the first dimension alone, clipped to the dataset.
  const auto middle = r.read_rows<uint8_t>("/sequences/clip0/frames", 1, 1, &dims);
  EXPECT_EQ(dims, (Dims{1, 8, 8, 3}));
  EXPECT_TRUE(std::equal(middle.begin(), middle.end(), frames.begin() + 8 * 8 * 3));
  EXPECT_EQ(r.read_rows<uint8_t>("/sequences/clip0/frames", 2, 5, &dims).size(), 8u * 8 * 3);
  EXPECT_EQ(dims[0], 1u);
  EXPECT_DOUBLE_EQ(r.read<double>("/sequences/clip0/t_video_s")[2], 2 / 240.0);
  EXPECT_EQ(r.read<int16_t>("/sequences/clip0/flow", &dims),
            (std::vector<int16_t>{-32768, -1, 0, 1, 32767, 123}));
  EXPECT_EQ(dims, (Dims{3, 2}));
  EXPECT_EQ(r.read_strings("/sequences/clip0/labels"),
            (std::vector<std::string>{"wood", "métal", ""}));
  EXPECT_EQ(r.attr_int("/", "schema_version"), 3);
  EXPECT_DOUBLE_EQ(r.attr_double("/sequences/clip0", "distance_m"), 12.5);
  EXPECT_EQ(r.attr_string("/sequences/clip0", "object"), "basketball");
  EXPECT_EQ(r.attr_enum("/sequences/clip0", "split"), "test");
  EXPECT_EQ(r.children("/sequences/clip0"),
            (std::vector<std::string>{"audio", "flow", "frames", "labels", "t_video_s"}));
  EXPECT_TRUE(r.exists("/sequences/clip0/audio"));
  EXPECT_FALSE(r.exists("/sequences/clip1/audio"));
  EXPECT_FALSE(r.has_attr("/sequences/clip0", "missing"));
  EXPECT_THROW(r.read<float>("/nope"), Error);
}

TEST(H5Store, AppendGrowsTheFirstDimension) {
  TempDir dir;
  const auto path = dir / "pairs.h5";
  H5Store s = H5Store::create(path);
  for (int batch = 0; batch < 3; ++batch) {
    std::vector<int32_t> rows(2 * 4, batch);
    s.append("/pairs/train/label", rows, {2, 4});
  }
  Dims d;
  const auto all = s.read<int32_t>("/pairs/train/label", &d);
  EXPECT_EQ(d, (Dims{6, 4}));
  EXPECT_EQ(all[5 * 4], 2);
  EXPECT_THROW(s.append("/pairs/train/label", std::vector<int32_t>(3, 0), {1, 3}), Error);
  s.commit();
  EXPECT_EQ(H5Store::open_read(path).dims("/pairs/train/label"), (Dims{6, 4}));
}

TEST(H5Store, InterruptedWriteNeverReplacesTheExistingStore) {
  TempDir dir;
  const auto path = dir / "store.h5";
  {
    H5Store s = H5Store::create(path);
    s.set_attr("/", "generation", int64_t{1});
    s.commit();
  }
  {
    H5Store s = H5Store::create(path);
    s.set_attr("/", "generation", int64_t{2});
    // Dropped without commit(), as when a run is interrupted.
  }
  EXPECT_EQ(H5Store::open_read(path).attr_int("/", "generation"), 1);
  {
    H5Store s = H5Store::update(path);
    s.write<int64_t>("/extra", {7}, {1});
  }
  EXPECT_FALSE(H5Store::open_read(path).exists("/extra"));
  {
    H5Store s = H5Store::update(path);
    s.write<int64_t>("/extra", {7}, {1});
    s.commit();
  }
  H5Store r = H5Store::open_read(path);
  EXPECT_EQ(r.attr_int("/", "generation"), 1);
  EXPECT_EQ(r.read<int64_t>("/extra")[0], 7);
  size_t files = 0;
  for (auto& e : std::filesystem::directory_iterator(dir.path())) files += e.is_regular_file();
  EXPECT_EQ(files, 1u) << "temporary store left behind";
}

// HDF5 stamps datasets with their creation time unless told not to: two
// stores written a second apart from the same data must still be the same
// bytes (docs/reliability.md, "Determinism").
TEST(H5Store, TheSameContentWrittenASecondLaterIsTheSameBytes) {
  TempDir dir;
  auto write = [&](const std::string& name) {
    H5Store s = H5Store::create(dir / name);
    s.write<float>("/a/values", {1.f, 2.f, 3.f}, {3});
    s.append<int32_t>("/a/rows", {1, 2}, {2});
    s.write_strings("/a/names", {"x", "y"});
    s.set_attr("/a", "note", std::string("same"));
    s.commit();
    std::ifstream in(dir / name, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const std::string first = write("one.h5");
  std::this_thread::sleep_for(std::chrono::milliseconds(1100));
  const std::string second = write("two.h5");
  ASSERT_FALSE(first.empty());
  EXPECT_TRUE(first == second) << "the stores differ in their bytes";
}

TEST(H5Store, NonHdf5FileIsAClearError) {
  TempDir dir;
  std::ofstream(dir / "fake.h5") << "not hdf5";
  try {
    H5Store::open_read(dir / "fake.h5");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("fake.h5"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("not a readable HDF5 store"), std::string::npos);
  }
  EXPECT_THROW(H5Store::open_read(dir / "missing.h5"), Error);
}

TEST(H5Store, ReadableByH5py) {
  if (fbd::testing::run_quiet("/usr/bin/python3 -c 'import h5py'") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  const auto path = dir / "store.h5";
  {
    H5Store s = H5Store::create(path);
    s.write<float>("/depth/train/distance_m", {2.5f, 10.0f}, {2});
    s.set_attr("/", "units", std::string("seconds, metres"));
    s.set_enum_attr("/depth", "kind", "oracle", {"detected", "oracle"});
    s.commit();
  }
  const std::string script = dir.path().string() + "/check.py";
  std::ofstream(script) << "import h5py, sys\n"
                           "f = h5py.File(sys.argv[1], 'r')\n"
                           "d = f['depth/train/distance_m'][:]\n"
                           "assert abs(d[1] - 10.0) < 1e-6, d\n"
                           "u = f.attrs['units']\n"
                           "u = u.decode() if isinstance(u, bytes) else u\n"
                           "assert u == 'seconds, metres', u\n"
                           "assert int(f['depth'].attrs['kind']) == 1\n";
  EXPECT_EQ(fbd::testing::run_quiet("/usr/bin/python3 " + script + " " + path.string()), 0);
}

// A store whose datasets say more than the file holds, made by h5py (HDF5's
// own writer) since ours refuses to write one. Seen reviewing what the store
// opener does with HDF5's answers while writing tests/fuzz/fuzz_h5_store.cc:
// read<T> allocated what the dimensions claimed, and read_strings let HDF5
// write a 2-D extent into one number.
TEST(H5Store, DatasetsLargerThanTheFileAreInputErrors) {
  if (fbd::testing::run_quiet("/usr/bin/python3 -c 'import h5py'") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  const auto path = dir / "claims.h5";
  const std::string script = dir.path().string() + "/make.py";
  std::ofstream(script) << "import h5py, sys\n"
                           "f = h5py.File(sys.argv[1], 'w', libver='latest')\n"
                           "f.create_dataset('huge', (1 << 40,), dtype='f4', chunks=(1024,))\n"
                           "f.create_dataset('grid', data=[['a', 'b'], ['c', 'd']],\n"
                           "                 dtype=h5py.string_dtype())\n"
                           "f.create_dataset('ok', data=[1.5, 2.5], dtype='f4')\n";
  ASSERT_EQ(fbd::testing::run_quiet("/usr/bin/python3 " + script + " " + path.string()), 0);
  const H5Store s = H5Store::open_read(path);
  EXPECT_EQ(s.read<float>("/ok"), (std::vector<float>{1.5f, 2.5f}));
  auto expect_error = [&](auto read, const std::string& reason) {
    try {
      read();
      ADD_FAILURE() << "no error, expected: " << reason;
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::kInput);
      EXPECT_NE(std::string(e.what()).find("claims.h5"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(reason), std::string::npos) << e.what();
    }
  };
  expect_error([&] { s.read<float>("/huge"); }, "but the file stores");
  expect_error([&] { s.read_rows<float>("/huge", 0, 4); }, "but the file stores");
  expect_error([&] { s.read_strings("/grid"); }, "strings must be a one-dimensional dataset");
}

// Every content a small store holds, read back in one string; throws
// fbd::Error when anything cannot be read.
std::string read_everything(const std::filesystem::path& path) {
  const H5Store s = H5Store::open_read(path);
  std::string out =
      s.attr_string("/", "tool") + "|" + std::to_string(s.attr_int("/", "schema_version"));
  for (const std::string& name : s.read_strings("/index/sequences")) out += "|" + name;
  for (float v : s.read<float>("/depth/distance_m")) out += "|" + std::to_string(v);
  for (int32_t v : s.read<int32_t>("/depth/rows")) out += "|" + std::to_string(v);
  return out + "|" + s.attr_enum("/depth", "kind") + "|" +
         std::to_string(s.attr_double("/depth", "scale"));
}

// Damage anywhere in a store must read as an error, never as other numbers or
// names: its structure carries HDF5's checksums and every chunk its own. Each
// byte of a small store is flipped in turn; in HDF5 1.8's format (what the
// store was written in before) a flip in a name or a value read back changed.
TEST(H5Store, EveryDamagedByteIsAnErrorOrChangesNothing) {
  TempDir dir;
  const auto path = dir / "small.h5";
  {
    H5Store s = H5Store::create(path);
    s.set_attr("/", "tool", std::string("fbd-build-dataset 1.0"));
    s.set_attr("/", "schema_version", int64_t{2});
    s.write_strings("/index/sequences", {"clip00001_0", "clip00002_0", ""});
    s.write<float>("/depth/distance_m", {2.5f, 10.0f, 42.25f}, {3});
    s.append<int32_t>("/depth/rows", {4, 5, 6}, {3});
    s.set_enum_attr("/depth", "kind", "oracle", {"detected", "oracle"});
    s.set_attr("/depth", "scale", 0.125);
    s.commit();
  }
  const std::string original = read_everything(path);
  std::ifstream in(path, std::ios::binary);
  const std::string bytes(std::istreambuf_iterator<char>(in), {});
  ASSERT_GT(bytes.size(), 1000u);
  const auto damaged = dir / "damaged.h5";
  int errors = 0, changed = 0;
  for (size_t i = 0; i < bytes.size(); ++i) {
    std::string copy = bytes;
    copy[i] = static_cast<char>(copy[i] ^ 0x5a);
    std::ofstream(damaged, std::ios::binary | std::ios::trunc) << copy;
    try {
      if (read_everything(damaged) != original) {
        ++changed;
        ADD_FAILURE() << "a flip at byte " << i << " read as other content";
      }
    } catch (const Error& e) {
      ++errors;
      EXPECT_NE(std::string(e.what()).find("damaged.h5"), std::string::npos) << e.what();
    }
    if (changed > 3) break;
  }
  // Most of a small store is structure and data; a few bytes are padding.
  EXPECT_GT(errors, static_cast<int>(bytes.size() / 2));
}

// Stores from other writers in the older format have no checksums to check:
// refused by name, with how to convert them; read unchecked when asked.
TEST(H5Store, FilesWithoutMetadataChecksumsAreRefusedUnlessAskedFor) {
  if (fbd::testing::run_quiet("/usr/bin/python3 -c 'import h5py'") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  const auto path = dir / "old.h5";
  const std::string script = dir.path().string() + "/make.py";
  std::ofstream(script)
      << "import h5py, sys\n"
         "f = h5py.File(sys.argv[1], 'w', libver='earliest')\n"
         "f.create_dataset('mask', data=[[1, 0], [0, 1]], dtype='u1')\n"
         "f.create_dataset('names', data=['a', 'bc'], dtype=h5py.string_dtype())\n";
  ASSERT_EQ(fbd::testing::run_quiet("/usr/bin/python3 " + script + " " + path.string()), 0);
  try {
    H5Store::open_read(path);
    ADD_FAILURE() << "an old-format file was opened as a store";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_NE(std::string(e.what()).find("old.h5"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("without metadata checksums"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("h5repack"), std::string::npos) << e.what();
  }
  EXPECT_THROW(H5Store::update(path), Error);
  const H5Store s = H5Store::open_read(path, H5Checks::kAnyFormat);
  EXPECT_EQ(s.read<uint8_t>("/mask"), (std::vector<uint8_t>{1, 0, 0, 1}));
  EXPECT_EQ(s.read_strings("/names"), (std::vector<std::string>{"a", "bc"}));
}

// HDF5 keeps a dataset's chunk in its cache and writes it when the dataset is
// closed. A write that cannot reach the file must fail there, not be printed
// by a destructor and forgotten: the disk may have room again by the time the
// store is committed (another worker gave its space back), and the store then
// held zeros under its final name. A file-size limit stands in for the full
// disk here (no mount needed); it is lifted before the store is discarded.
TEST(H5Store, AChunkThatCannotBeWrittenIsAnErrorEvenWhenLaterWritesSucceed) {
  TempDir dir;
  const auto path = dir / "store.h5";
  std::vector<float> data(64 * 1024);  // 256 KiB, one chunk, held by the cache
  uint32_t x = 12345;
  for (auto& v : data) v = static_cast<float>(x = x * 1664525u + 1013904223u);
  rlimit old{};
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_signal = std::signal(SIGXFSZ, SIG_IGN);
  bool threw = false;
  std::string why;
  {
    H5Store s = H5Store::create(path);
    s.write("/first", std::vector<int32_t>{1, 2, 3}, {3});
    rlimit small = old;
    small.rlim_cur = 64 * 1024;
    ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
    try {
      s.write("/data", data, {data.size()});
    } catch (const Error& e) {
      threw = true;
      why = e.what();
    }
    ::setrlimit(RLIMIT_FSIZE, &old);
    if (!threw) {
      s.write("/after", std::vector<int32_t>{4}, {1});
      s.commit();
    }
  }
  std::signal(SIGXFSZ, old_signal);
  EXPECT_TRUE(threw) << "the store was committed with a chunk that never reached the file";
  EXPECT_NE(why.find("/data"), std::string::npos) << why;
  EXPECT_FALSE(std::filesystem::exists(path));
  if (!threw && std::filesystem::exists(path)) {
    EXPECT_EQ(H5Store::open_read(path).read<float>("/data"), data);
  }
}

}  // namespace
}  // namespace fbd::io
