// Fuzz target: the intrinsics reader (ParseIntrinsics, the in-memory half of
// ReadIntrinsics): nlohmann-json's parser on a .intr name and yaml-cpp on a
// .yaml name, the plain keys, the Berkeley .intr keys ("_fx", ...), ROS
// camera_info (YAML and JSON) and K-matrix forms, number, integer, matrix and
// distortion checks, validation.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  for (const char* name : {"fuzz.intr", "fuzz.yaml"}) {
    try {
      const gads::CameraIntrinsics k = gads::ParseIntrinsics(gads::fuzz::Bytes(data, size), name);
      std::string error;
      FUZZ_EXPECT(k.IsValid(&error), "returned intrinsics are valid");
    } catch (const gads::InputError&) {
    }
  }
  return 0;
}
