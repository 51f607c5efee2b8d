// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file
/// The depth files of a gads-driver --folder (docs/cli.md): depth_N.<ext>
/// frames in order of N, and a single depth.<ext> (what `gads synth`
/// writes) as the frame before them. One file per frame: when a frame is
/// there in several formats (`gads synth` writes depth.npy and depth.png),
/// the first of .npy, .exr, .tif, .tiff, .png is sent (float metres before
/// 16-bit millimetres).

#include <string>
#include <vector>

namespace gads::driver {

/// The frame files of `dir`, in order; InputError naming the folder when it
/// is no directory or holds no depth file.
std::vector<std::string> ListDepthFrames(const std::string& dir);

/// The N of depth_N.<ext> ("" for depth.<ext>): pose_<N>.json is that
/// frame's camera pose (pose.json for depth.<ext>).
std::string FrameIndexOf(const std::string& path);

}  // namespace gads::driver
