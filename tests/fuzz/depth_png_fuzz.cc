// Fuzz target: the 16-bit PNG depth reader (ReadDepthMap on a .png file:
// the signature check, OpenCV's imread through the lazily loaded imgcodecs,
// the type check, the png_scale conversion).
//
// libpng rejects a chunk whose CRC does not match, so nearly every mutant
// of a PNG would test that one check. Before the file is written, the CRC
// of every complete chunk is recomputed (a cheap structure-aware step), so
// mutations of IHDR (size, bit depth, colour type), IDAT and the ancillary
// chunks reach the decoder. Inputs that are not PNG are written unchanged.
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <vector>

#include <zlib.h>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

namespace {

std::uint32_t LoadBE(const std::uint8_t* p) {
  return (std::uint32_t(p[0]) << 24) | (std::uint32_t(p[1]) << 16) | (std::uint32_t(p[2]) << 8) |
         p[3];
}

// Rewrites the CRC of each chunk that fits in the bytes.
void FixChunkCrcs(std::vector<std::uint8_t>* png) {
  static const std::uint8_t kSignature[8] = {0x89, 'P', 'N', 'G', 0x0d, 0x0a, 0x1a, 0x0a};
  std::vector<std::uint8_t>& b = *png;
  if (b.size() < 8 || std::memcmp(b.data(), kSignature, 8) != 0) return;
  std::size_t at = 8;
  while (b.size() - at >= 12) {  // length, type, data, CRC
    const std::uint32_t length = LoadBE(&b[at]);
    if (length > b.size() - at - 12) return;
    const std::uint32_t crc =
        static_cast<std::uint32_t>(crc32(0L, &b[at + 4], static_cast<uInt>(length + 4)));
    std::uint8_t* out = &b[at + 8 + length];
    for (int i = 0; i < 4; ++i) out[i] = static_cast<std::uint8_t>(crc >> (24 - 8 * i));
    at += 12 + length;
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static gads::fuzz::TempFile file(".png");
  std::vector<std::uint8_t> bytes(data, data + size);
  FixChunkCrcs(&bytes);
  const gads::DepthReadOptions options;
  try {
    const cv::Mat depth = gads::ReadDepthMap(file.Write(bytes.data(), bytes.size()), options);
    gads::fuzz::ExpectSanitizedDepth(depth, options.range);
  } catch (const gads::InputError&) {
  }
  return 0;
}
