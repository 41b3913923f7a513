// Ground truth JSON (io/truth.h).
#include "fbd/io/truth.h"
#include "fuzz_input.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const auto path = fbd::fuzz::write_input(data, size, ".json");
  fbd::fuzz::expect_clean([&] { fbd::io::read_truth(path); });
  return 0;
}
