// The HDF5 store opener (io/h5_store.h), walked the way the training loader
// meets a store: the schema version, then every group and dataset with its
// dimensions, numbers and number or enum attributes. HDF5's own parsing is
// Debian's libhdf5; what we ask of it and do with its answers is ours.
//
// Strings too: the store's are fixed-length, inside checksummed structure
// (variable-length ones live in HDF5's unchecked global heap, which libhdf5
// 1.10.8 overruns when damaged; docs/reliability.md, "Fuzzing").
#include "fbd/io/h5_store.h"
#include "fuzz_input.h"

namespace {

void walk(const fbd::io::H5Store& store, const std::string& group, int depth, int& budget) {
  for (const std::string& name : store.children(group)) {
    if (--budget < 0) return;
    const std::string path = (group == "/" ? "" : group) + "/" + name;
    try {
      if (depth < 4) walk(store, path, depth + 1, budget);
      continue;
    } catch (const fbd::Error&) {
      // not a group: read it as a dataset
    }
    if (store.has_attr(path, "flow_scale_px")) store.attr_double(path, "flow_scale_px");
    if (store.has_attr(path, "frame_full_index")) store.attr_int(path, "frame_full_index");
    if (store.has_attr(path, "kind")) store.attr_enum(path, "kind");
    if (store.has_attr(path, "note")) store.attr_string(path, "note");
    try {
      store.read_strings(path);
    } catch (const fbd::Error&) {
      // not a string dataset
    }
    store.dims(path);
    store.read_rows<float>(path, 0, 2);
    store.read<uint8_t>(path);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".h5");
  fbd::fuzz::expect_clean([&] {
    const fbd::io::H5Store store = fbd::io::H5Store::open_read(path);
    if (store.has_attr("/", "schema_version")) store.attr_int("/", "schema_version");
    if (store.has_attr("/", "tool")) store.attr_string("/", "tool");
    int budget = 64;
    walk(store, "/", 0, budget);
  });
  return 0;
}
