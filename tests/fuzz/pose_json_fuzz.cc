// Fuzz target: the JSON camera pose reader (ParsePose on a .json name:
// nlohmann-json's parser, the position/translation + quaternion_wxyz and
// matrix forms, rigidity).
// ParsePose is the in-memory half of ReadPose.
#include <cstddef>
#include <cstdint>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/core/pose.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const gads::Pose X_WC = gads::ParsePose(gads::fuzz::Bytes(data, size), "fuzz.json");
    FUZZ_EXPECT(X_WC.matrix().allFinite(), "returned pose is finite");
    FUZZ_EXPECT(gads::IsRigid(X_WC, 1e-9), "returned pose is rigid");
  } catch (const gads::InputError&) {
  }
  return 0;
}
