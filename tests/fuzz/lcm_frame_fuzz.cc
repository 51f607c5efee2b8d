// Fuzz target: an untrusted depth_frame_t payload through what gadsd does
// with it (daemon/src/receiver.cc, planning.cc): DecodeDepthFrame (the wire
// walk, then lcm-gen's decoder), CheckDepthFrame (every header field),
// DepthFrameToImage (zlib, byte order, scaling, pose, overrides). Run twice:
// under the daemon's default limits, and under the tightest limits a config
// allows (1 KiB, 16 x 16 px), which sends small inputs down the too-large
// paths as well.
//
// Properties checked besides "no crash, no exception but InputError":
//  * every rejection carries a message (gadsd answers with it);
//  * a payload that decodes re-encodes to exactly the same bytes;
//  * a frame that passes CheckDepthFrame converts (or fails on its zlib
//    stream only), into a depth map of the frame's size with every pixel
//    finite and >= 0, valid intrinsics and a rigid pose.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "gads/core/check.h"
#include "gads/core/pose.h"
#include "gads/lcm_client/lcm_convert.h"

namespace {

void Run(const std::uint8_t* data, std::size_t size, const gads::FrameLimits& limits) {
  gads::depth_frame_t frame{};
  const gads::DecodeResult decoded =
      gads::DecodeDepthFrame(data, static_cast<std::int64_t>(size), limits, &frame);
  if (decoded.kind != gads::DecodeResult::Kind::kOk) {
    FUZZ_EXPECT(!decoded.message.empty(), "an undecodable payload is answered with a message");
    FUZZ_EXPECT(!decoded.peek.has_request_id || decoded.peek.fingerprint_ok,
                "a request id is recovered only from a depth_frame_t");
    return;
  }
  FUZZ_EXPECT(decoded.message.empty(), "a decoded payload has no error message");

  // The decoder consumed exactly the message: encoding it gives the input.
  const int encoded_size = frame.getEncodedSize();
  FUZZ_EXPECT(encoded_size == static_cast<int>(size), "re-encoded size equals the payload's");
  std::vector<std::uint8_t> encoded(static_cast<std::size_t>(encoded_size));
  FUZZ_EXPECT(frame.encode(encoded.data(), 0, encoded_size) == encoded_size, "re-encoding");
  FUZZ_EXPECT(std::memcmp(encoded.data(), data, size) == 0, "re-encoded bytes equal the payload");

  const gads::FrameCheck check = gads::CheckDepthFrame(frame, limits);
  if (check.kind != gads::FrameCheck::Kind::kOk) {
    FUZZ_EXPECT(!check.message.empty(), "an invalid frame is answered with a message");
    return;
  }
  gads::DecodedFrame out;
  try {
    out = gads::DepthFrameToImage(frame, limits);
  } catch (const gads::InputError& e) {
    // Only the pixel payload is left to reject once the header passed.
    FUZZ_EXPECT(frame.compression == gads::depth_frame_t::COMPRESSION_ZLIB,
                "a frame that passed CheckDepthFrame fails only on its zlib stream");
    FUZZ_EXPECT(std::string(e.what()).rfind("data: zlib stream", 0) == 0,
                "the zlib failure names the data field");
    return;
  }
  const cv::Mat& depth = out.image.depth;
  FUZZ_EXPECT(depth.type() == CV_32FC1 && depth.rows == frame.height && depth.cols == frame.width,
              "the depth map has the frame's size");
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      FUZZ_EXPECT(std::isfinite(row[c]) && row[c] >= 0.0f, "every depth is finite and >= 0");
    }
  }
  std::string error;
  FUZZ_EXPECT(out.image.intrinsics.IsValid(&error), "the intrinsics are valid");
  FUZZ_EXPECT(out.X_WC.has_value() == (frame.pose_known != 0), "a pose exactly when pose_known");
  if (out.X_WC) FUZZ_EXPECT(gads::IsRigid(*out.X_WC, 1e-9), "the pose is rigid");
  FUZZ_EXPECT(out.stage == frame.stage, "the stage is kept");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Run(data, size, gads::FrameLimits{});
  Run(data, size, gads::FrameLimits{1024, 16, 16});
  return 0;
}
