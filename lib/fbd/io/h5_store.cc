#include "fbd/io/h5_store.h"

#include <H5Cpp.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>

#include "fbd/core/atomic_file.h"
#include "fbd/core/error.h"

namespace fbd::io {
namespace fs = std::filesystem;

namespace {

// The HDF5 library is not built thread-safe on Debian: serialize every call.
std::recursive_mutex& h5_mutex() {
  static std::recursive_mutex m;
  return m;
}

std::atomic<bool>& left_open() {
  static std::atomic<bool> flag{false};
  return flag;
}

const H5::PredType& mem_type(H5Type t) {
  switch (t) {
    case H5Type::kUInt8:
      return H5::PredType::NATIVE_UINT8;
    case H5Type::kInt16:
      return H5::PredType::NATIVE_INT16;
    case H5Type::kInt32:
      return H5::PredType::NATIVE_INT32;
    case H5Type::kInt64:
      return H5::PredType::NATIVE_INT64;
    case H5Type::kFloat32:
      return H5::PredType::NATIVE_FLOAT;
    case H5Type::kFloat64:
      return H5::PredType::NATIVE_DOUBLE;
  }
  return H5::PredType::NATIVE_UINT8;
}

size_t type_size(H5Type t) {
  switch (t) {
    case H5Type::kUInt8:
      return 1;
    case H5Type::kInt16:
      return 2;
    case H5Type::kInt32:
    case H5Type::kFloat32:
      return 4;
    default:
      return 8;
  }
}

std::vector<hsize_t> to_h(const Dims& d) {
  return std::vector<hsize_t>(d.begin(), d.end());
}

// Datasets without their creation and modification times (HDF5 records them
// by default), so the same inputs write the same bytes (docs/reliability.md,
// "Determinism").
H5::DSetCreatPropList untimed_dataset() {
  H5::DSetCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  return props;
}

// Groups likewise; the file's creation list carries the root group's.
hid_t untimed_group() {
  static const hid_t props = [] {
    const hid_t g = H5Pcreate(H5P_GROUP_CREATE);
    H5Pset_obj_track_times(g, false);
    return g;
  }();
  return props;
}

H5::FileCreatPropList untimed_file() {
  H5::FileCreatPropList props;
  H5Pset_obj_track_times(props.getId(), false);
  return props;
}

// HDF5 says only "write failed"; the system's reason, when it is one a
// user can act on, follows it.
std::string system_reason(int err) {
  switch (err) {
    case ENOSPC:
    case EDQUOT:
    case EFBIG:
    case EROFS:
    case EIO:
    case EACCES:
      return std::string(" (") + std::strerror(err) + ")";
    default:
      return "";
  }
}

// Files written with HDF5 1.10's format: a superblock, object headers, chunk
// indexes and heaps that carry checksums, which libhdf5 checks on every read.
// A damaged byte in the store's structure then reads as a clean error; in the
// 1.8 format libhdf5 parses it unchecked and can overrun its own buffers.
H5::FileAccPropList checksummed_format() {
  H5::FileAccPropList props;
  props.setLibverBounds(H5F_LIBVER_V110, H5F_LIBVER_LATEST);
  return props;
}

// The version byte of the file's superblock, found where HDF5 looks for its
// signature (offset 0, then 512, 1024, 2048, ...); -1 when none is found.
int superblock_version(const fs::path& path) {
  static const char kSignature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  std::ifstream in(path, std::ios::binary);
  std::error_code ec;
  const uintmax_t size = fs::file_size(path, ec);
  if (!in || ec) return -1;
  for (uintmax_t at = 0; at + 9 <= size; at = at == 0 ? 512 : at * 2) {
    char head[9];
    in.seekg(static_cast<std::streamoff>(at));
    if (!in.read(head, 9)) return -1;
    if (std::memcmp(head, kSignature, 8) == 0) return static_cast<unsigned char>(head[8]);
  }
  return -1;
}

std::string parent_of(const std::string& p) {
  const auto slash = p.find_last_of('/');
  return slash == std::string::npos || slash == 0 ? "/" : p.substr(0, slash);
}

void check_format(const fs::path& path, H5Checks checks) {
  if (checks == H5Checks::kAnyFormat) return;
  const int version = superblock_version(path);
  if (version < 0)
    throw_input_error(path.string(), "not a readable HDF5 store (no HDF5 signature)");
  if (version < 2)
    throw_input_error(path.string(),
                      "an HDF5 file without metadata checksums (superblock version " +
                          std::to_string(version) +
                          "), as HDF5 1.8's format and h5py's defaults write: rebuild it with "
                          "fbd-build-dataset, or convert it with `h5repack -L IN OUT`");
}

}  // namespace

struct H5Store::State {
  fs::path final_path;
  std::unique_ptr<AtomicFile> temp;  // null in read mode
  std::unique_ptr<H5::H5File> file_ptr;
  bool open = false;
  H5::H5File& file_ref() { return *file_ptr; }

  // Closes once. A close that fails (a full disk) leaves HDF5's file half
  // torn down, and closing it again (~H5File does) crashes inside HDF5: the
  // handle is let go instead; the temporary is removed all the same.
  void close() {
    if (!open) return;
    open = false;
    try {
      file_ptr->close();
    } catch (...) {
      (void)file_ptr.release();
      left_open() = true;
      throw;
    }
  }

  // "<file>: <object>", so a message reads "error: <file>: <why>".
  std::string where(const std::string& object) const { return final_path.string() + ": " + object; }

  template <typename Fn>
  void with(const std::string& p, Fn fn) {
    if (p == "/" || p.empty()) return fn(*file_ptr);
    if (file_ptr->childObjType(p) == H5O_TYPE_GROUP) {
      H5::Group g = file_ptr->openGroup(p);
      fn(g);
    } else {
      H5::DataSet d = file_ptr->openDataSet(p);
      fn(d);
    }
  }
};

template <typename Fn>
auto guarded(const std::string& where, const std::string& what, Fn fn) {
  std::lock_guard<std::recursive_mutex> lock(h5_mutex());
  errno = 0;
  try {
    return fn();
  } catch (const H5::Exception& e) {
    throw_input_error(where, what + ": " + e.getDetailMsg() + system_reason(errno));
  }
}

H5Store::H5Store(std::unique_ptr<State> state) : state_(std::move(state)) {}
H5Store::H5Store(H5Store&&) noexcept = default;
H5Store& H5Store::operator=(H5Store&&) noexcept = default;

H5Store::~H5Store() {
  if (!state_) return;
  std::lock_guard<std::recursive_mutex> lock(h5_mutex());
  // A writing store that was not committed is thrown away: emptying its
  // temporary first gives its space back, so the close's last metadata
  // writes fit on a disk that filled up under it.
  if (state_->temp && state_->open) {
    std::error_code ec;
    fs::resize_file(state_->temp->temp_path(), 0, ec);
  }
  try {
    state_->close();
  } catch (...) {
  }
}

H5Store H5Store::create(const fs::path& path) {
  auto s = std::make_unique<State>();
  s->final_path = path;
  s->temp = std::make_unique<AtomicFile>(path);
  H5::Exception::dontPrint();
  guarded(path.string(), "cannot create store", [&] {
    s->file_ptr = std::make_unique<H5::H5File>(s->temp->temp_path().string(), H5F_ACC_TRUNC,
                                               untimed_file(), checksummed_format());
    return 0;
  });
  s->open = true;
  return H5Store(std::move(s));
}

H5Store H5Store::update(const fs::path& path) {
  if (!fs::exists(path)) throw_input_error(path.string(), "no such store");
  auto s = std::make_unique<State>();
  s->final_path = path;
  s->temp = std::make_unique<AtomicFile>(path);
  check_format(path, H5Checks::kChecksummed);
  std::error_code ec;
  fs::copy_file(path, s->temp->temp_path(), fs::copy_options::overwrite_existing, ec);
  if (ec) throw_input_error(path.string(), "cannot copy store for update: " + ec.message());
  H5::Exception::dontPrint();
  guarded(path.string(), "not a readable HDF5 store", [&] {
    s->file_ptr =
        std::make_unique<H5::H5File>(s->temp->temp_path().string(), H5F_ACC_RDWR,
                                     H5::FileCreatPropList::DEFAULT, checksummed_format());
    return 0;
  });
  s->open = true;
  return H5Store(std::move(s));
}

H5Store H5Store::open_read(const fs::path& path, H5Checks checks) {
  if (!fs::exists(path)) throw_input_error(path.string(), "no such store");
  check_format(path, checks);
  auto s = std::make_unique<State>();
  s->final_path = path;
  H5::Exception::dontPrint();
  guarded(path.string(), "not a readable HDF5 store", [&] {
    s->file_ptr = std::make_unique<H5::H5File>(path.string(), H5F_ACC_RDONLY);
    return 0;
  });
  s->open = true;
  return H5Store(std::move(s));
}

bool h5_store_left_open() {
  return left_open();
}

const fs::path& H5Store::path() const {
  return state_->final_path;
}

void H5Store::commit() {
  if (!state_->temp) throw_internal_error(state_->final_path.string(), "store opened read-only");
  guarded(state_->final_path.string(), "cannot finish store", [&] {
    state_->file_ptr->flush(H5F_SCOPE_GLOBAL);
    state_->close();
    return 0;
  });
  state_->temp->commit();
}

bool H5Store::exists(const std::string& p) const {
  if (p == "/" || p.empty()) return true;
  return guarded(state_->where(p), "lookup failed", [&] {
    // Walk the path so a missing parent is not an error.
    std::string partial;
    size_t pos = 1;
    while (true) {
      const auto next = p.find('/', pos);
      partial = p.substr(0, next);
      if (!state_->file_ptr->nameExists(partial)) return false;
      if (next == std::string::npos) return true;
      pos = next + 1;
    }
  });
}

void H5Store::create_group(const std::string& g) {
  guarded(state_->where(g), "cannot create group", [&] {
    size_t pos = 1;
    while (pos <= g.size()) {
      const auto next = g.find('/', pos);
      const std::string partial = g.substr(0, next);
      if (!state_->file_ptr->nameExists(partial)) {
        const hid_t made = H5Gcreate2(state_->file_ptr->getId(), partial.c_str(), H5P_DEFAULT,
                                      untimed_group(), H5P_DEFAULT);
        if (made < 0) throw H5::GroupIException("H5Gcreate2", "cannot create group " + partial);
        H5Gclose(made);
      }
      if (next == std::string::npos) break;
      pos = next + 1;
    }
    return 0;
  });
}

std::vector<std::string> H5Store::children(const std::string& g) const {
  return guarded(state_->where(g), "cannot list group", [&] {
    H5::Group group = state_->file_ptr->openGroup(g);
    std::vector<std::string> out;
    for (hsize_t i = 0; i < group.getNumObjs(); ++i) out.push_back(group.getObjnameByIdx(i));
    std::sort(out.begin(), out.end());
    return out;
  });
}

void H5Store::remove(const std::string& p) {
  guarded(state_->where(p), "cannot remove", [&] {
    state_->file_ptr->unlink(p);
    return 0;
  });
}

Dims H5Store::dims(const std::string& p) const {
  return guarded(state_->where(p), "cannot open dataset", [&] {
    H5::DataSpace space = state_->file_ptr->openDataSet(p).getSpace();
    std::vector<hsize_t> d(static_cast<size_t>(space.getSimpleExtentNdims()));
    space.getSimpleExtentDims(d.data());
    return Dims(d.begin(), d.end());
  });
}

void H5Store::write_raw(const std::string& p, H5Type type, const void* data, size_t count,
                        const Dims& dims, const DatasetOptions& options, bool append) {
  uint64_t n = 1;
  for (auto d : dims) n *= d;
  if (n != count || dims.empty())
    throw_internal_error(state_->where(p), "data size does not match its dimensions");
  create_group(parent_of(p));
  guarded(state_->where(p), append ? "cannot append" : "cannot write dataset", [&] {
    const auto h = to_h(dims);
    if (append && state_->file_ptr->nameExists(p)) {
      H5::DataSet ds = state_->file_ptr->openDataSet(p);
      H5::DataSpace space = ds.getSpace();
      std::vector<hsize_t> cur(static_cast<size_t>(space.getSimpleExtentNdims()));
      space.getSimpleExtentDims(cur.data());
      if (cur.size() != h.size() || !std::equal(cur.begin() + 1, cur.end(), h.begin() + 1))
        throw_internal_error(state_->where(p), "appended rows have a different shape");
      std::vector<hsize_t> grown = cur;
      grown[0] += h[0];
      ds.extend(grown.data());
      H5::DataSpace file_space = ds.getSpace();
      std::vector<hsize_t> offset(h.size(), 0);
      offset[0] = cur[0];
      file_space.selectHyperslab(H5S_SELECT_SET, h.data(), offset.data());
      H5::DataSpace mem(static_cast<int>(h.size()), h.data());
      ds.write(data, mem_type(type), mem, file_space);
      ds.close();
      return 0;
    }
    if (state_->file_ptr->nameExists(p)) state_->file_ptr->unlink(p);
    std::vector<hsize_t> max = h;
    if (append) max[0] = H5S_UNLIMITED;
    H5::DataSpace space(static_cast<int>(h.size()), h.data(), max.data());
    H5::DSetCreatPropList props = untimed_dataset();
    // Chunk along the first dimension to roughly target_chunk_bytes.
    std::vector<hsize_t> chunk = h;
    uint64_t row_bytes = type_size(type);
    for (size_t i = 1; i < h.size(); ++i) row_bytes *= std::max<hsize_t>(h[i], 1);
    chunk[0] = std::max<hsize_t>(
        1, std::min<hsize_t>(std::max<hsize_t>(h[0], 1), options.target_chunk_bytes / row_bytes));
    for (auto& c : chunk) c = std::max<hsize_t>(c, 1);
    props.setChunk(static_cast<int>(chunk.size()), chunk.data());
    if (options.compression_level > 0) {
      if (options.shuffle) props.setShuffle();
      props.setDeflate(options.compression_level);
    }
    // A checksum on every chunk: a damaged byte of data reads as an error,
    // never as a different number.
    props.setFletcher32();
    H5::DataSet ds = state_->file_ptr->createDataSet(p, mem_type(type), space, props);
    if (n > 0) ds.write(data, mem_type(type));
    // A chunk the cache held is written here: a close that fails lost data
    // (its destructor would only print that), so it is an error like the
    // write's own.
    ds.close();
    return 0;
  });
}

void H5Store::read_rows_raw(const std::string& p, H5Type type, void* data, uint64_t first,
                            uint64_t count) const {
  guarded(state_->where(p), "cannot read rows of dataset", [&] {
    if (count == 0) return 0;
    H5::DataSet ds = state_->file_ptr->openDataSet(p);
    H5::DataSpace file_space = ds.getSpace();
    std::vector<hsize_t> d(static_cast<size_t>(file_space.getSimpleExtentNdims()));
    file_space.getSimpleExtentDims(d.data());
    std::vector<hsize_t> offset(d.size(), 0), extent = d;
    offset[0] = first;
    extent[0] = count;
    file_space.selectHyperslab(H5S_SELECT_SET, extent.data(), offset.data());
    H5::DataSpace mem(static_cast<int>(extent.size()), extent.data());
    ds.read(data, mem_type(type), mem, file_space);
    return 0;
  });
}

void H5Store::check_size(const std::string& p, const Dims& d, size_t element_bytes) const {
  uint64_t bytes = element_bytes;
  for (uint64_t x : d) {
    if (x != 0 && bytes > std::numeric_limits<uint64_t>::max() / x)
      throw_input_error(state_->where(p), "dataset dimensions overflow");
    bytes *= x;
  }
  const uint64_t stored = guarded(state_->where(p), "cannot open dataset", [&] {
    return static_cast<uint64_t>(state_->file_ptr->openDataSet(p).getStorageSize());
  });
  // Deflate packs at most about 1032:1; more than that over the stored bytes
  // is not data anyone wrote.
  if (bytes > 1032 * stored + (uint64_t{1} << 20))
    throw_input_error(state_->where(p), "dataset declares " + std::to_string(bytes) +
                                            " bytes but the file stores " + std::to_string(stored));
}

void H5Store::read_raw(const std::string& p, H5Type type, void* data, size_t count) const {
  guarded(state_->where(p), "cannot read dataset", [&] {
    if (count > 0) state_->file_ptr->openDataSet(p).read(data, mem_type(type));
    return 0;
  });
}

// Strings are fixed-length (padded to the longest value): they sit inside the
// dataset's chunks or the checksummed object header, where variable-length
// strings would live in HDF5's global heap, which has no checksum and which
// libhdf5 1.10 overruns when it is damaged (docs/reliability.md, "Fuzzing").
namespace {
H5::StrType fixed_string_type(size_t longest) {
  H5::StrType type(H5::PredType::C_S1, std::max<size_t>(longest, 1));
  type.setStrpad(H5T_STR_NULLPAD);
  type.setCset(H5T_CSET_UTF8);
  return type;
}
}  // namespace

void H5Store::write_strings(const std::string& p, const std::vector<std::string>& values) {
  create_group(parent_of(p));
  guarded(state_->where(p), "cannot write strings", [&] {
    if (state_->file_ptr->nameExists(p)) state_->file_ptr->unlink(p);
    size_t longest = 0;
    for (const auto& v : values) longest = std::max(longest, v.size());
    const H5::StrType type = fixed_string_type(longest);
    hsize_t n = values.size(), unlimited = H5S_UNLIMITED, chunk = std::max<hsize_t>(n, 1);
    H5::DataSpace space(1, &n, &unlimited);
    H5::DSetCreatPropList props = untimed_dataset();
    props.setChunk(1, &chunk);
    props.setFletcher32();
    H5::DataSet ds = state_->file_ptr->createDataSet(p, type, space, props);
    std::vector<char> packed(values.size() * type.getSize(), '\0');
    for (size_t i = 0; i < values.size(); ++i)
      std::copy(values[i].begin(), values[i].end(), packed.begin() + i * type.getSize());
    if (!values.empty()) ds.write(packed.data(), type);
    ds.close();
    return 0;
  });
}

std::vector<std::string> H5Store::read_strings(const std::string& p) const {
  return guarded(state_->where(p), "cannot read strings", [&] {
    H5::DataSet ds = state_->file_ptr->openDataSet(p);
    // HDF5 writes one extent per dimension: a 2-D dataset would overrun `n`.
    if (ds.getSpace().getSimpleExtentNdims() != 1)
      throw_input_error(state_->where(p), "strings must be a one-dimensional dataset");
    hsize_t n = 0;
    ds.getSpace().getSimpleExtentDims(&n);
    const H5::StrType file_type = ds.getStrType();
    const bool variable = file_type.isVariableStr();
    // A reference of a variable-length string takes 16 bytes in the file.
    const uint64_t item_bytes = variable ? 16 : std::max<uint64_t>(file_type.getSize(), 1);
    if (n > (1032 * ds.getStorageSize() + (uint64_t{1} << 20)) / item_bytes)
      throw_input_error(state_->where(p),
                        "declares " + std::to_string(n) + " strings, more than the file stores");
    std::vector<std::string> out;
    if (n == 0) return out;
    if (!variable) {
      H5::StrType type = fixed_string_type(file_type.getSize());
      std::vector<char> packed(n * type.getSize(), '\0');
      ds.read(packed.data(), type);
      for (hsize_t i = 0; i < n; ++i) {
        const char* s = packed.data() + i * type.getSize();
        out.emplace_back(s, strnlen(s, type.getSize()));
      }
      return out;
    }
    // Variable-length strings, as other writers (h5py) make them.
    H5::StrType type(H5::PredType::C_S1, H5T_VARIABLE);
    type.setCset(file_type.getCset());
    std::vector<char*> ptrs(n, nullptr);
    ds.read(ptrs.data(), type);
    for (char* s : ptrs) out.emplace_back(s ? s : "");
    H5::DataSet::vlenReclaim(ptrs.data(), type, ds.getSpace());
    return out;
  });
}

void H5Store::set_attr(const std::string& p, const std::string& name, const std::string& value) {
  guarded(state_->where(p), "cannot set attribute " + name, [&] {
    state_->with(p, [&](H5::H5Object& o) {
      if (o.attrExists(name)) o.removeAttr(name);
      const H5::StrType type = fixed_string_type(value.size());
      H5::Attribute a = o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR));
      std::vector<char> padded(type.getSize(), '\0');
      std::copy(value.begin(), value.end(), padded.begin());
      a.write(type, padded.data());
    });
    return 0;
  });
}

void H5Store::set_attr(const std::string& p, const std::string& name, double value) {
  guarded(state_->where(p), "cannot set attribute " + name, [&] {
    state_->with(p, [&](H5::H5Object& o) {
      if (o.attrExists(name)) o.removeAttr(name);
      o.createAttribute(name, H5::PredType::NATIVE_DOUBLE, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_DOUBLE, &value);
    });
    return 0;
  });
}

void H5Store::set_attr(const std::string& p, const std::string& name, int64_t value) {
  guarded(state_->where(p), "cannot set attribute " + name, [&] {
    state_->with(p, [&](H5::H5Object& o) {
      if (o.attrExists(name)) o.removeAttr(name);
      o.createAttribute(name, H5::PredType::NATIVE_INT64, H5::DataSpace(H5S_SCALAR))
          .write(H5::PredType::NATIVE_INT64, &value);
    });
    return 0;
  });
}

void H5Store::set_enum_attr(const std::string& p, const std::string& name, const std::string& value,
                            const std::vector<std::string>& labels) {
  const auto it = std::find(labels.begin(), labels.end(), value);
  if (it == labels.end())
    throw_internal_error(state_->where(p), "'" + value + "' is not a label of " + name);
  guarded(state_->where(p), "cannot set attribute " + name, [&] {
    H5::EnumType type(H5::PredType::NATIVE_INT32);
    for (int32_t i = 0; i < static_cast<int32_t>(labels.size()); ++i) type.insert(labels[i], &i);
    const int32_t code = static_cast<int32_t>(it - labels.begin());
    state_->with(p, [&](H5::H5Object& o) {
      if (o.attrExists(name)) o.removeAttr(name);
      o.createAttribute(name, type, H5::DataSpace(H5S_SCALAR)).write(type, &code);
    });
    return 0;
  });
}

bool H5Store::has_attr(const std::string& p, const std::string& name) const {
  return guarded(state_->where(p), "cannot read attribute " + name, [&] {
    bool has = false;
    state_->with(p, [&](H5::H5Object& o) { has = o.attrExists(name); });
    return has;
  });
}

std::string H5Store::attr_string(const std::string& p, const std::string& name) const {
  return guarded(state_->where(p), "cannot read attribute " + name, [&] {
    std::string out;
    state_->with(p, [&](H5::H5Object& o) {
      H5::Attribute a = o.openAttribute(name);
      a.read(a.getStrType(), out);
    });
    return out;
  });
}

double H5Store::attr_double(const std::string& p, const std::string& name) const {
  return guarded(state_->where(p), "cannot read attribute " + name, [&] {
    double v = 0;
    state_->with(
        p, [&](H5::H5Object& o) { o.openAttribute(name).read(H5::PredType::NATIVE_DOUBLE, &v); });
    return v;
  });
}

int64_t H5Store::attr_int(const std::string& p, const std::string& name) const {
  return guarded(state_->where(p), "cannot read attribute " + name, [&] {
    int64_t v = 0;
    state_->with(
        p, [&](H5::H5Object& o) { o.openAttribute(name).read(H5::PredType::NATIVE_INT64, &v); });
    return v;
  });
}

std::string H5Store::attr_enum(const std::string& p, const std::string& name) const {
  return guarded(state_->where(p), "cannot read attribute " + name, [&] {
    std::string label;
    state_->with(p, [&](H5::H5Object& o) {
      H5::Attribute a = o.openAttribute(name);
      H5::EnumType type = a.getEnumType();
      int32_t code = 0;
      a.read(type, &code);
      label = type.nameOf(&code, 256);
    });
    return label;
  });
}

}  // namespace fbd::io
