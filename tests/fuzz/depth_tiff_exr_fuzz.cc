// Fuzz target: the float depth readers (ReadDepthMap on a .tif/.exr file:
// imread, the 32-bit float single-channel check). The path ends in .exr
// (which also makes ReadDepthMap enable OpenCV's EXR codec); imread picks
// the decoder by signature, so the TIFF and EXR seeds of the corpus reach
// libtiff and OpenEXR both, through the same production code as .tif.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gads::fuzz::TempFile file(".exr");
  const gads::DepthReadOptions options;
  try {
    const cv::Mat depth = gads::ReadDepthMap(file.Write(data, size), options);
    gads::fuzz::ExpectSanitizedDepth(depth, options.range);
  } catch (const gads::InputError&) {
  }
  return 0;
}
