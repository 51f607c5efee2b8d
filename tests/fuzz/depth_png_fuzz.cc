// Fuzz target: the 16-bit PNG depth reader (ReadDepthMap on a .png file:
// OpenCV's imread through the lazily loaded imgcodecs, the type check, the
// png_scale conversion). imread picks the decoder by the file's signature,
// not its name, so every codec OpenCV has is reachable from here.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gads::fuzz::TempFile file(".png");
  const gads::DepthReadOptions options;
  try {
    const cv::Mat depth = gads::ReadDepthMap(file.Write(data, size), options);
    gads::fuzz::ExpectSanitizedDepth(depth, options.range);
  } catch (const gads::InputError&) {
  }
  return 0;
}
