// SPDX-License-Identifier: BSD-3-Clause
// Links the installed gads::lcm_client (and through it gads::proto_lcm, the
// generated message headers, and LCM): a depth image becomes a zlib-compressed
// depth_frame_t, is encoded into LCM bytes, decoded and converted back; the
// depths must come back within the uint16 millimetre quantisation. Prints
// "lcm round trip ok ..." (exit 1 otherwise).
#include <cmath>
#include <cstdint>
#include <iostream>
#include <vector>

#include "gads/core/synthetic_scene.h"
#include "gads/depth_frame_t.hpp"
#include "gads/lcm_client/lcm_convert.h"

int main() {
  gads::DepthImage image;
  image.intrinsics = gads::DefaultSyntheticIntrinsics();
  const gads::Pose X_WC = gads::StraightDownCamera(0.6);
  image.depth = gads::RenderSyntheticScene(gads::MakeClutterScene(3, 0.1, 3), image.intrinsics, X_WC)
                    .depth;

  gads::FrameEncoding encoding;  // uint16 millimetres
  encoding.zlib = true;
  const gads::depth_frame_t frame = gads::MakeDepthFrame(image, &X_WC, encoding, 42, "consumer");
  std::vector<std::uint8_t> bytes(frame.getEncodedSize());
  frame.encode(bytes.data(), 0, static_cast<int>(bytes.size()));

  gads::depth_frame_t decoded;
  const gads::FrameLimits limits;
  const gads::DecodeResult r =
      gads::DecodeDepthFrame(bytes.data(), static_cast<std::int64_t>(bytes.size()), limits, &decoded);
  if (r.kind != gads::DecodeResult::Kind::kOk) {
    std::cerr << "decode failed: " << r.message << "\n";
    return 1;
  }
  const gads::DecodedFrame back = gads::DepthFrameToImage(decoded, limits);
  if (decoded.request_id != 42 || decoded.robot != "consumer" || !back.X_WC ||
      back.image.depth.size() != image.depth.size()) {
    std::cerr << "header fields changed in the round trip\n";
    return 1;
  }
  double max_error = 0.0;
  for (int v = 0; v < image.depth.rows; ++v) {
    for (int u = 0; u < image.depth.cols; ++u) {
      max_error = std::max(max_error, std::abs(double(image.depth.at<float>(v, u)) -
                                               double(back.image.depth.at<float>(v, u))));
    }
  }
  if (max_error > 0.0005 + 1e-6) {
    std::cerr << "depth changed by " << max_error << " m\n";
    return 1;
  }
  std::cout << "lcm round trip ok: " << bytes.size() << " bytes for " << image.depth.cols << "x"
            << image.depth.rows << ", max depth error " << max_error << " m\n";
  return 0;
}
