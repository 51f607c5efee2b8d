// Fuzz target: the .npy depth reader (ParseNpyDepth, the in-memory half of
// ReadDepthMap for .npy: magic, version, header dict, dtype, shape, data).
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const gads::DepthReadOptions options;
  try {
    const cv::Mat depth = gads::ParseNpyDepth(gads::fuzz::Bytes(data, size), "fuzz.npy", options);
    gads::fuzz::ExpectSanitizedDepth(depth, options.range);
  } catch (const gads::InputError&) {
  }
  return 0;
}
