#include "fbd/core/zip_archive.h"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <fstream>
#include <string>
#include <vector>

#include "fbd/core/error.h"

namespace fbd {
namespace fs = std::filesystem;

namespace {

constexpr uint32_t kEndRecord = 0x06054b50;
constexpr uint32_t kZip64EndRecord = 0x06064b50;
constexpr uint32_t kZip64Locator = 0x07064b50;
constexpr uint32_t kCentralEntry = 0x02014b50;
constexpr uint32_t kLocalHeader = 0x04034b50;
constexpr size_t kEndRecordBytes = 22;
constexpr size_t kCentralEntryBytes = 46;
constexpr size_t kLocalHeaderBytes = 30;

uint64_t le(const uint8_t* p, int bytes) {
  uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

class Reader {
 public:
  explicit Reader(const fs::path& path) : path_(path), in_(path, std::ios::binary) {
    if (!in_) throw_input_error(path.string(), "cannot open file");
    std::error_code ec;
    size_ = fs::file_size(path, ec);
    if (ec) throw_input_error(path.string(), "cannot read file size: " + ec.message());
  }
  uint64_t size() const { return size_; }
  // Reads `n` bytes at `at`; false when they lie past the end.
  bool read(uint64_t at, size_t n, uint8_t* out) {
    if (at > size_ || n > size_ - at) return false;
    in_.clear();
    in_.seekg(static_cast<std::streamoff>(at));
    return static_cast<bool>(
        in_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(n)));
  }
  std::vector<uint8_t> bytes(uint64_t at, size_t n, const std::string& what) {
    std::vector<uint8_t> out(n);
    if (!read(at, n, out.data())) damaged(what + " lies past the end of the file");
    return out;
  }
  [[noreturn]] void damaged(const std::string& why) const {
    throw_input_error(path_.string(), "damaged archive: " + why);
  }

 private:
  fs::path path_;
  std::ifstream in_;
  uint64_t size_ = 0;
};

struct Entry {
  std::string name;
  uint16_t flags = 0, method = 0;
  uint32_t crc = 0;
  uint64_t compressed = 0, uncompressed = 0, local_offset = 0;
};

// The end record: the last 22 bytes unless a comment (up to 64 KiB) follows.
bool find_end_record(Reader& r, uint64_t& at) {
  const uint64_t span = std::min<uint64_t>(r.size(), kEndRecordBytes + 0xffff);
  if (span < kEndRecordBytes) return false;
  std::vector<uint8_t> tail(span);
  if (!r.read(r.size() - span, span, tail.data())) return false;
  for (size_t i = span - kEndRecordBytes + 1; i-- > 0;) {
    if (le(&tail[i], 4) != kEndRecord) continue;
    // The comment must end where the file does.
    if (i + kEndRecordBytes + le(&tail[i + 20], 2) != span) continue;
    at = r.size() - span + i;
    return true;
  }
  return false;
}

std::string entry_name(const Entry& e) {
  std::string shown;
  for (const char c : e.name.substr(0, 80))
    shown +=
        (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) ? '?' : c;
  return "entry '" + shown + "'";
}

// The entry's sizes and offset where the 32-bit fields say "see zip64".
void read_zip64_extra(Reader& r, const uint8_t* extra, size_t length, Entry& e) {
  for (size_t at = 0; at + 4 <= length;) {
    const uint64_t id = le(extra + at, 2), n = le(extra + at + 2, 2);
    if (at + 4 + n > length) r.damaged(entry_name(e) + ": an extra field runs past its record");
    if (id == 0x0001) {
      size_t k = at + 4;
      auto next = [&](uint64_t& field) {
        if (field != 0xffffffff) return;
        if (k + 8 > at + 4 + n) r.damaged(entry_name(e) + ": a short zip64 field");
        field = le(extra + k, 8);
        k += 8;
      };
      next(e.uncompressed);
      next(e.compressed);
      next(e.local_offset);
      return;
    }
    at += 4 + n;
  }
}

// CRC-32 of the entry's data as stored (method 0) or inflated (method 8),
// with the exact size its record gives.
uint32_t entry_crc(Reader& r, const Entry& e, uint64_t data_at) {
  constexpr size_t kChunk = size_t{1} << 20;
  std::vector<uint8_t> in(kChunk);
  uLong crc = crc32(0L, Z_NULL, 0);
  if (e.method == 0) {
    if (e.compressed != e.uncompressed) r.damaged(entry_name(e) + ": stored sizes disagree");
    for (uint64_t done = 0; done < e.compressed;) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(kChunk, e.compressed - done));
      if (!r.read(data_at + done, n, in.data()))
        r.damaged(entry_name(e) + ": its data lies past the end of the file");
      crc = crc32(crc, in.data(), static_cast<uInt>(n));
      done += n;
    }
    return static_cast<uint32_t>(crc);
  }
  z_stream z{};
  if (inflateInit2(&z, -MAX_WBITS) != Z_OK) throw_internal_error("zlib", "inflateInit2 failed");
  std::vector<uint8_t> out(kChunk);
  uint64_t read_in = 0, produced = 0;
  int status = Z_OK;
  while (status != Z_STREAM_END) {
    if (z.avail_in == 0) {
      const size_t n = static_cast<size_t>(std::min<uint64_t>(kChunk, e.compressed - read_in));
      if (n == 0) break;
      if (!r.read(data_at + read_in, n, in.data())) {
        inflateEnd(&z);
        r.damaged(entry_name(e) + ": its data lies past the end of the file");
      }
      read_in += n;
      z.next_in = in.data();
      z.avail_in = static_cast<uInt>(n);
    }
    z.next_out = out.data();
    z.avail_out = static_cast<uInt>(out.size());
    status = inflate(&z, Z_NO_FLUSH);
    const size_t got = out.size() - z.avail_out;
    produced += got;
    if ((status != Z_OK && status != Z_STREAM_END) || produced > e.uncompressed) {
      inflateEnd(&z);
      r.damaged(entry_name(e) + ": its compressed data does not inflate to its size");
    }
    crc = crc32(crc, out.data(), static_cast<uInt>(got));
  }
  inflateEnd(&z);
  if (status != Z_STREAM_END || produced != e.uncompressed)
    r.damaged(entry_name(e) + ": its compressed data does not inflate to its size");
  return static_cast<uint32_t>(crc);
}

}  // namespace

bool verify_zip_archive(const fs::path& path, ZipSummary* summary) {
  Reader r(path);
  uint64_t end_at = 0;
  if (!find_end_record(r, end_at)) return false;
  const auto end = r.bytes(end_at, kEndRecordBytes, "the end record");
  if (le(&end[4], 2) != 0 || le(&end[6], 2) != 0) r.damaged("an archive split over several disks");
  uint64_t count = le(&end[10], 2), dir_size = le(&end[12], 4), dir_at = le(&end[16], 4);
  if (count == 0xffff || dir_size == 0xffffffff || dir_at == 0xffffffff) {
    // Zip64: the locator sits just before the end record.
    if (end_at < 20) r.damaged("no zip64 locator before the end record");
    const auto loc = r.bytes(end_at - 20, 20, "the zip64 locator");
    if (le(&loc[0], 4) != kZip64Locator) r.damaged("no zip64 locator before the end record");
    const auto end64 = r.bytes(le(&loc[8], 8), 56, "the zip64 end record");
    if (le(&end64[0], 4) != kZip64EndRecord) r.damaged("the zip64 end record is missing");
    count = le(&end64[32], 8);
    dir_size = le(&end64[40], 8);
    dir_at = le(&end64[48], 8);
  }
  if (dir_at > end_at || dir_size > end_at - dir_at)
    r.damaged("the central directory lies outside the file");
  if (count > dir_size / kCentralEntryBytes)
    r.damaged("the central directory is too small for its " + std::to_string(count) + " entries");
  const std::vector<uint8_t> dir =
      r.bytes(dir_at, static_cast<size_t>(dir_size), "the central directory");
  ZipSummary sum;
  size_t at = 0;
  for (uint64_t i = 0; i < count; ++i) {
    if (at + kCentralEntryBytes > dir.size() || le(&dir[at], 4) != kCentralEntry)
      r.damaged("central directory record " + std::to_string(i) + " is not one");
    const uint8_t* rec = &dir[at];
    Entry e;
    e.flags = static_cast<uint16_t>(le(rec + 8, 2));
    e.method = static_cast<uint16_t>(le(rec + 10, 2));
    e.crc = static_cast<uint32_t>(le(rec + 16, 4));
    e.compressed = le(rec + 20, 4);
    e.uncompressed = le(rec + 24, 4);
    const size_t name_len = le(rec + 28, 2), extra_len = le(rec + 30, 2),
                 comment_len = le(rec + 32, 2);
    e.local_offset = le(rec + 42, 4);
    if (at + kCentralEntryBytes + name_len + extra_len + comment_len > dir.size())
      r.damaged("central directory record " + std::to_string(i) + " runs past the directory");
    e.name.assign(reinterpret_cast<const char*>(rec + kCentralEntryBytes), name_len);
    read_zip64_extra(r, rec + kCentralEntryBytes + name_len, extra_len, e);
    at += kCentralEntryBytes + name_len + extra_len + comment_len;

    if (e.flags & 0x1) r.damaged(entry_name(e) + " is encrypted");
    if (e.method != 0 && e.method != 8)
      r.damaged(entry_name(e) + ": compression method " + std::to_string(e.method) +
                ", which LibTorch does not read");
    const auto local = r.bytes(e.local_offset, kLocalHeaderBytes, entry_name(e) + "'s header");
    if (le(&local[0], 4) != kLocalHeader)
      r.damaged(entry_name(e) + ": no header where the directory points");
    // LibTorch finds entries by the directory's names: a damaged one would
    // send it to the wrong data, so the header's copy must agree.
    const size_t local_name_len = le(&local[26], 2);
    const auto local_name =
        r.bytes(e.local_offset + kLocalHeaderBytes, local_name_len, entry_name(e) + "'s header");
    if (local_name_len != name_len ||
        !std::equal(local_name.begin(), local_name.end(), e.name.begin()))
      r.damaged(entry_name(e) + ": its name differs between its header and the directory");
    const uint64_t data_at =
        e.local_offset + kLocalHeaderBytes + local_name_len + le(&local[28], 2);
    if (data_at > dir_at || e.compressed > dir_at - data_at)
      r.damaged(entry_name(e) + ": its data runs into the central directory");
    if (entry_crc(r, e, data_at) != e.crc)
      r.damaged(entry_name(e) + " does not match its checksum (CRC-32)");
    ++sum.entries;
    sum.data_bytes += e.uncompressed;
  }
  if (summary) *summary = sum;
  return true;
}

}  // namespace fbd
