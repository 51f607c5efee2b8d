// SPDX-License-Identifier: BSD-3-Clause
// gads-driver's --folder listing (client/driver/frame_folder.h): depth_N
// frames in order, one file per frame, and the output of `gads synth` sent
// as it is.
#include <filesystem>
#include <fstream>

#include <gtest/gtest.h>

#include "frame_folder.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/lcm_client/lcm_convert.h"
#include "test_util.h"

namespace gads::driver {
namespace {

namespace fs = std::filesystem;

std::string Folder(const std::string& name) {
  const std::string dir = testing::TempDir() + "/" + name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(DriverFolder, FramesInOrderOfNOneFilePerFrame) {
  const std::string dir = Folder("frames");
  for (const std::string name : {"depth_2.png", "depth_10.npy", "depth_1.npy", "depth_1.png", "notes.txt",
                                 "depth_x.npy", "depth_1.color.png", "depth.color.png"})
    std::ofstream(dir + "/" + name) << "x";
  const std::vector<std::string> frames = ListDepthFrames(dir);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(fs::path(frames[0]).filename(), "depth_1.npy");  // .npy before .png
  EXPECT_EQ(fs::path(frames[1]).filename(), "depth_2.png");
  EXPECT_EQ(fs::path(frames[2]).filename(), "depth_10.npy");
  EXPECT_EQ(FrameIndexOf(frames[2]), "10");
  EXPECT_EQ(FrameIndexOf(dir + "/depth.npy"), "");
}

TEST(DriverFolder, AnEmptyOrMissingFolderNamesIt) {
  const std::string dir = Folder("empty");
  try {
    ListDepthFrames(dir);
    FAIL() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(dir + ": no depth.<ext> or depth_N.<ext> files"), std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ListDepthFrames(dir + "/missing"), InputError);
}

// `gads synth` writes depth.npy and depth.png (the same frame) and the
// picture depth.color.png: the driver sends depth.npy once (not the
// picture), and the frame it builds decodes to the image.
TEST(DriverFolder, SendsTheOutputOfGadsSynth) {
  const std::string dir = Folder("synth");
  const testing::CommandRun r =
      testing::RunCommand(std::string(GADS_CLI) + " synth --out " + dir + " --num-objects 3 --seed 2");
  ASSERT_EQ(r.code, 0) << r.out;
  ASSERT_TRUE(fs::exists(dir + "/depth.color.png")) << r.out;
  EXPECT_GT(fs::file_size(dir + "/depth.color.png"), 100u);
  const std::vector<std::string> frames = ListDepthFrames(dir);
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(fs::path(frames[0]).filename(), "depth.npy");
  const DepthImage image = ReadDepthImage(frames[0], dir + "/intrinsics.json", DepthReadOptions{});
  const Pose X_WC = ReadPose(dir + "/camera_pose.json");
  FrameEncoding encoding;
  encoding.encoding = depth_frame_t::ENCODING_FLOAT32;  // gads-driver's default
  const depth_frame_t f = MakeDepthFrame(image, &X_WC, encoding, 0, "");
  const DecodedFrame decoded = DepthFrameToImage(f, FrameLimits{});
  ASSERT_EQ(decoded.image.depth.size(), image.depth.size());
  EXPECT_TRUE(decoded.X_WC.has_value());
  EXPECT_EQ(cv::norm(decoded.image.depth, image.depth, cv::NORM_INF), 0.0);
}

}  // namespace
}  // namespace gads::driver
