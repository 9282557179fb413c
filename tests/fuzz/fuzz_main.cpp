/// \file
/// libFuzzer entry point; WB_FUZZ_TARGET names the function of fuzz_targets.hpp.
#include "tests/fuzz/fuzz_targets.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  return wb::fuzz::WB_FUZZ_TARGET(data, size);
}
