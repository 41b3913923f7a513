#pragma once
// A small typed wrapper over HDF5 for the dataset store: groups, chunked and
// compressed datasets, appendable datasets, string/number/enum attributes.
// Writing modes work on a temporary copy renamed into place by commit(), so an
// interrupted run never leaves a half-written store under the final name.
#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace fbd::io {

enum class H5Type { kUInt8, kInt16, kInt32, kInt64, kFloat32, kFloat64 };

template <typename T>
struct H5TypeOf;
template <>
struct H5TypeOf<uint8_t> {
  static constexpr H5Type value = H5Type::kUInt8;
};
template <>
struct H5TypeOf<int16_t> {
  static constexpr H5Type value = H5Type::kInt16;
};
template <>
struct H5TypeOf<int32_t> {
  static constexpr H5Type value = H5Type::kInt32;
};
template <>
struct H5TypeOf<int64_t> {
  static constexpr H5Type value = H5Type::kInt64;
};
template <>
struct H5TypeOf<float> {
  static constexpr H5Type value = H5Type::kFloat32;
};
template <>
struct H5TypeOf<double> {
  static constexpr H5Type value = H5Type::kFloat64;
};

using Dims = std::vector<uint64_t>;

struct DatasetOptions {
  int compression_level = 4;  // deflate 0–9; 0 disables compression
  bool shuffle = true;
  uint64_t target_chunk_bytes = 1 << 20;
};

// What opening asks of a file's structure. Our writer uses HDF5 1.10's
// format, whose metadata carries checksums, so a damaged store is a clean
// error; files from other writers in the older format (truth masks made with
// h5py's defaults) are read unchecked, as libhdf5 reads them.
enum class H5Checks { kChecksummed, kAnyFormat };

class H5Store {
 public:
  static H5Store create(const std::filesystem::path& path);  // new store (replaces on commit)
  static H5Store update(const std::filesystem::path& path);  // edit a copy of an existing store
  static H5Store open_read(const std::filesystem::path& path,
                           H5Checks checks = H5Checks::kChecksummed);

  H5Store(H5Store&&) noexcept;
  H5Store& operator=(H5Store&&) noexcept;
  ~H5Store();  // without commit(), a writing store's temporary is removed

  void commit();
  const std::filesystem::path& path() const;

  bool exists(const std::string& object_path) const;
  void create_group(const std::string& group_path);  // creates parents as needed
  std::vector<std::string> children(const std::string& group_path) const;
  void remove(const std::string& object_path);
  Dims dims(const std::string& dataset_path) const;

  template <typename T>
  void write(const std::string& dataset_path, const std::vector<T>& data, const Dims& dims,
             const DatasetOptions& options = {}) {
    write_raw(dataset_path, H5TypeOf<T>::value, data.data(), data.size(), dims, options, false);
  }
  // Creates an appendable dataset (unlimited first dimension) or appends rows to it.
  template <typename T>
  void append(const std::string& dataset_path, const std::vector<T>& data, const Dims& dims,
              const DatasetOptions& options = {}) {
    write_raw(dataset_path, H5TypeOf<T>::value, data.data(), data.size(), dims, options, true);
  }
  template <typename T>
  std::vector<T> read(const std::string& dataset_path, Dims* dims_out = nullptr) const {
    std::vector<T> out;
    const Dims d = dims(dataset_path);
    check_size(dataset_path, d, sizeof(T));
    uint64_t n = 1;
    for (auto x : d) n *= x;
    out.resize(n);
    read_raw(dataset_path, H5TypeOf<T>::value, out.data(), n);
    if (dims_out) *dims_out = d;
    return out;
  }

  // Rows [first, first + count) along the first dimension, clipped to the
  // dataset; `dims_out` gets the dimensions of what was read.
  template <typename T>
  std::vector<T> read_rows(const std::string& dataset_path, uint64_t first, uint64_t count,
                           Dims* dims_out = nullptr) const {
    Dims d = dims(dataset_path);
    if (d.empty()) return read<T>(dataset_path, dims_out);
    check_size(dataset_path, d, sizeof(T));
    first = std::min<uint64_t>(first, d[0]);
    count = std::min<uint64_t>(count, d[0] - first);
    uint64_t row = 1;
    for (size_t i = 1; i < d.size(); ++i) row *= d[i];
    std::vector<T> out(count * row);
    read_rows_raw(dataset_path, H5TypeOf<T>::value, out.data(), first, count);
    d[0] = count;
    if (dims_out) *dims_out = d;
    return out;
  }

  void write_strings(const std::string& dataset_path, const std::vector<std::string>& values);
  std::vector<std::string> read_strings(const std::string& dataset_path) const;

  void set_attr(const std::string& object_path, const std::string& name, const std::string& value);
  void set_attr(const std::string& object_path, const std::string& name, double value);
  void set_attr(const std::string& object_path, const std::string& name, int64_t value);
  // An HDF5 enum attribute: `value` must be one of `labels`.
  void set_enum_attr(const std::string& object_path, const std::string& name,
                     const std::string& value, const std::vector<std::string>& labels);
  bool has_attr(const std::string& object_path, const std::string& name) const;
  std::string attr_string(const std::string& object_path, const std::string& name) const;
  double attr_double(const std::string& object_path, const std::string& name) const;
  int64_t attr_int(const std::string& object_path, const std::string& name) const;
  std::string attr_enum(const std::string& object_path, const std::string& name) const;

 private:
  struct State;
  explicit H5Store(std::unique_ptr<State> state);
  // Throws fbd::Error (input) when `dims` overflow or hold more data than the
  // dataset's stored bytes can, so a corrupt file cannot ask for terabytes.
  void check_size(const std::string& path, const Dims& dims, size_t element_bytes) const;
  void write_raw(const std::string& path, H5Type type, const void* data, size_t count,
                 const Dims& dims, const DatasetOptions& options, bool append);
  void read_raw(const std::string& path, H5Type type, void* data, size_t count) const;
  void read_rows_raw(const std::string& path, H5Type type, void* data, uint64_t first,
                     uint64_t count) const;
  std::unique_ptr<State> state_;
};

// True once a store's close failed (a full disk). HDF5 keeps such a file
// open however it is let go, and its own teardown at exit closes it again
// and crashes: a program that saw this ends without that teardown
// (tool::Command does).
bool h5_store_left_open();

}  // namespace fbd::io
