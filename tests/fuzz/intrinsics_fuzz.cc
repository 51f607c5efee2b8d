// Fuzz target: the intrinsics reader (ParseIntrinsics, the in-memory half of
// ReadIntrinsics): OpenCV's JSON parser, the plain keys and the Berkeley
// .intr keys ("_fx", ...), number and integer checks, validation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const gads::CameraIntrinsics k =
        gads::ParseIntrinsics(gads::fuzz::Bytes(data, size), "fuzz.intr");
    std::string error;
    FUZZ_EXPECT(k.IsValid(&error), "returned intrinsics are valid");
  } catch (const gads::InputError&) {
  }
  return 0;
}
