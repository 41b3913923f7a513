// The archive check in front of LibTorch's readers (core/zip_archive.h): what
// every fbd-train model, checkpoint and TorchScript network passes before
// LibTorch, which checks none of the archive's checksums, reads it. The
// harness has no LibTorch: with the checksums checked, mutated inputs stop
// here (docs/reliability.md, "Fuzzing").
#include "fbd/core/zip_archive.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".pt");
  fbd::fuzz::expect_clean([&] {
    fbd::ZipSummary summary;
    if (!fbd::verify_zip_archive(path, &summary)) return;
    // Every entry has a 46-byte directory record and deflate packs at most
    // about 1032:1: more than that was not read from this input.
    if (summary.entries > size / 46) fbd::fuzz::finding("more entries than the directory holds");
    if (summary.data_bytes > 1032 * static_cast<uint64_t>(size) + 1024)
      fbd::fuzz::finding("more data than the input can hold");
  });
  return 0;
}
