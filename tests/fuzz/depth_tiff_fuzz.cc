// Fuzz target: the 32-bit float TIFF depth reader (ReadDepthMap on a .tif file: the
// signature check, imread through libtiff, the 32-bit float single-channel
// check).
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gads::fuzz::TempFile file(".tif");
  const gads::DepthReadOptions options;
  try {
    const cv::Mat depth = gads::ReadDepthMap(file.Write(data, size), options);
    gads::fuzz::ExpectSanitizedDepth(depth, options.range);
  } catch (const gads::InputError&) {
  }
  return 0;
}
