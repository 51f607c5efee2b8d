#pragma once
/// @file
/// The frame every benchmark plans on: 10 objects of synthetic clutter seen
/// from a slightly tilted 640 x 480 camera 0.62 m above the table.

#include "gads/core/depth_image.h"
#include "gads/core/synthetic_scene.h"

namespace gads::bench {

/// The shared benchmark frame (rendered once).
inline const DepthImage& ClutterFrame() {
  static const DepthImage image = [] {
    const SyntheticScene scene = MakeClutterScene(10, 0.13, 3);
    const Pose X_WC = LookAtCamera({0.0, -0.15, 0.62}, {0, 0, 0});
    DepthImage d;
    d.intrinsics = DefaultSyntheticIntrinsics();
    d.depth = RenderSyntheticScene(scene, d.intrinsics, X_WC).depth;
    return d;
  }();
  return image;
}

}  // namespace gads::bench
