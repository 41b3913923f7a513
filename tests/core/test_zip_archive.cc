// The checksum check in front of LibTorch's readers (core/zip_archive.h), on
// archives Python's zipfile writes: stored and deflated entries, a comment,
// zip64 records.
#include "fbd/core/zip_archive.h"

#include <gtest/gtest.h>

#include <fstream>
#include <iterator>
#include <string>

#include "../support/temp_dir.h"
#include "fbd/core/error.h"

namespace fbd {
namespace {

namespace fs = std::filesystem;
using fbd::testing::TempDir;

std::string read_all(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

void write_all(const fs::path& p, const std::string& bytes) {
  std::ofstream(p, std::ios::binary | std::ios::trunc) << bytes;
}

// An archive like LibTorch's: weights stored, code deflated; zip64 forced on
// one entry and a comment at the end when asked.
fs::path make_archive(const TempDir& dir, const std::string& name, bool zip64) {
  const fs::path script = dir / "make.py", out = dir / name;
  std::ofstream(script)
      << "import sys, zipfile\n"
         "z = zipfile.ZipFile(sys.argv[1], 'w', allowZip64=True)\n"
         "z.writestr(zipfile.ZipInfo('m/data/0'), bytes(range(256)) * 8)\n"
         "z.writestr('m/code/forward.py', 'def forward(x):\\n  return x\\n' * 20,\n"
         "           compress_type=zipfile.ZIP_DEFLATED)\n"
         "if sys.argv[2] == '1':\n"
         "    with z.open('m/data/1', 'w', force_zip64=True) as f:\n"
         "        f.write(b'\\x01\\x02' * 300)\n"
         "    z.comment = b'written by the test'\n"
         "z.close()\n";
  const std::string cmd =
      "/usr/bin/python3 " + script.string() + " " + out.string() + " " + (zip64 ? "1" : "0");
  EXPECT_EQ(fbd::testing::run_quiet(cmd), 0) << cmd;
  return out;
}

std::string reason_of(const fs::path& p) {
  try {
    verify_zip_archive(p);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::kInput);
    EXPECT_EQ(e.subject(), p.string());
    return e.reason();
  }
  return "";
}

TEST(ZipArchive, WellFormedArchivesPassAndOtherFilesAreNotArchives) {
  TempDir dir;
  ZipSummary sum;
  EXPECT_TRUE(verify_zip_archive(make_archive(dir, "plain.zip", false), &sum));
  EXPECT_EQ(sum.entries, 2u);
  EXPECT_EQ(sum.data_bytes, 2048u + 27u * 20u);
  EXPECT_TRUE(verify_zip_archive(make_archive(dir, "zip64.zip", true), &sum));
  EXPECT_EQ(sum.entries, 3u);
  write_all(dir / "text.pt", "not an archive at all\n");
  EXPECT_FALSE(verify_zip_archive(dir / "text.pt"));
  write_all(dir / "empty.pt", "");
  EXPECT_FALSE(verify_zip_archive(dir / "empty.pt"));
  EXPECT_THROW(verify_zip_archive(dir / "missing.pt"), Error);
}

// The property LibTorch lacks: each damaged byte of an entry's data is named.
TEST(ZipArchive, ADamagedByteOfAnyEntryIsNamed) {
  TempDir dir;
  for (const bool zip64 : {false, true}) {
    const fs::path good = make_archive(dir, zip64 ? "a64.zip" : "a.zip", zip64);
    const std::string bytes = read_all(good);
    struct Case {
      std::string marker;  // bytes inside the entry's data
      std::string entry;
    };
    std::vector<Case> cases = {{std::string("\x10\x11\x12\x13", 4), "m/data/0"}};
    if (zip64) cases.push_back({std::string("\x01\x02\x01\x02", 4), "m/data/1"});
    for (const Case& c : cases) {
      const size_t at = bytes.find(c.marker);
      ASSERT_NE(at, std::string::npos);
      std::string damaged = bytes;
      damaged[at + 1] = static_cast<char>(damaged[at + 1] ^ 0x20);
      write_all(dir / "damaged.zip", damaged);
      const std::string why = reason_of(dir / "damaged.zip");
      EXPECT_NE(why.find("entry '" + c.entry + "' does not match its checksum"), std::string::npos)
          << why;
    }
    // And every other byte flipped: mostly errors; the rest are bytes no
    // reader looks at (timestamps, the comment, local copies of the names).
    int errors = 0;
    for (size_t i = 0; i < bytes.size(); i += 2) {
      std::string damaged = bytes;
      damaged[i] = static_cast<char>(damaged[i] ^ 0x5a);
      write_all(dir / "damaged.zip", damaged);
      try {
        verify_zip_archive(dir / "damaged.zip");
      } catch (const Error&) {
        ++errors;
      }
    }
    EXPECT_GT(errors, static_cast<int>(bytes.size() / 2 * 3 / 4));
  }
}

TEST(ZipArchive, BrokenStructureIsAnErrorNotAReadPastTheFile) {
  TempDir dir;
  const std::string bytes = read_all(make_archive(dir, "a.zip", false));
  const size_t end = bytes.rfind("PK\x05\x06");
  ASSERT_NE(end, std::string::npos);
  // The central directory's offset pointing past the file.
  std::string moved = bytes;
  moved[end + 16] = '\xff', moved[end + 17] = '\xff', moved[end + 18] = '\xff',
              moved[end + 19] = '\x7f';
  write_all(dir / "moved.zip", moved);
  EXPECT_NE(reason_of(dir / "moved.zip").find("central directory lies outside the file"),
            std::string::npos);
  // More entries than the directory holds.
  std::string many = bytes;
  many[end + 10] = '\x00', many[end + 11] = '\x7f';
  write_all(dir / "many.zip", many);
  EXPECT_NE(reason_of(dir / "many.zip").find("too small for its 32512 entries"), std::string::npos);
  // A compression method LibTorch does not read, as the directory says it.
  const size_t code = bytes.rfind("m/code/forward.py");
  ASSERT_NE(code, std::string::npos);
  std::string method = bytes;
  method[code - 46 + 10] = '\x0c';
  write_all(dir / "method.zip", method);
  EXPECT_NE(reason_of(dir / "method.zip").find("compression method 12"), std::string::npos);
}

}  // namespace
}  // namespace fbd
