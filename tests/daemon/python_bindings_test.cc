// The generated Python bindings interoperate with the C++ ones: Python
// decodes a plan_t the C++ side encoded, and the C++ side decodes and
// converts a depth_frame_t that Python encoded.
#include <cstdlib>
#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "gads/lcm_client/lcm_convert.h"
#include "test_util.h"

namespace gads {
namespace {

TEST(PythonBindings, EncodeDecodeAcrossLanguages) {
  if (std::system("python3 -c 'import struct' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3 not found: skipping the Python bindings check";
  }
  const std::string dir = testing::TempDir();
  PlanResult r;
  r.status = PlanStatus::kOk;
  r.method = Method::kSmoothedNormals;
  r.k = 6;
  Grasp6 g;
  g.width = 0.042;
  r.grasp = g;
  r.grasps = {g, g, g};
  r.directions.resize(5);
  AlternativeGrasp alternative;
  alternative.grasp.quality = 0.25;
  r.alternatives = {alternative};
  plan_t plan = PlanResultToLcm(r);
  plan.robot = "cpp";
  std::vector<std::uint8_t> bytes(plan.getEncodedSize());
  plan.encode(bytes.data(), 0, static_cast<int>(bytes.size()));
  std::ofstream(dir + "/plan.bin", std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), bytes.size());

  const std::string cmd = std::string("python3 '") + GADS_PYTHON_CHECK + "' '" + GADS_LCM_PYTHON_DIR +
                          "' '" + dir + "/plan.bin' '" + dir + "/frame.bin' > '" + dir +
                          "/py.txt' 2>&1";
  const int rc = std::system(cmd.c_str());
  std::stringstream out;
  out << std::ifstream(dir + "/py.txt").rdbuf();
  ASSERT_EQ(rc, 0) << out.str();
  EXPECT_NE(out.str().find("plan status=0 method=smoothed-normals k=6 grasps=3 directions=5 "
                           "width=0.042 robot=cpp"),
            std::string::npos)
      << out.str();
  EXPECT_NE(out.str().find("alternatives=1 first_quality=0.25"), std::string::npos) << out.str();

  std::ifstream in(dir + "/frame.bin", std::ios::binary);
  const std::string frame_bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  depth_frame_t f;
  const DecodeResult d = DecodeDepthFrame(frame_bytes.data(), frame_bytes.size(), FrameLimits{}, &f);
  ASSERT_EQ(d.kind, DecodeResult::Kind::kOk) << d.message;
  const DecodedFrame frame = DepthFrameToImage(f, FrameLimits{});
  EXPECT_EQ(f.request_id, 4242);
  EXPECT_EQ(f.robot, "py");
  EXPECT_EQ(frame.image.intrinsics, (CameraIntrinsics{50, 51, 1.5, 1.0, 4, 3}));
  EXPECT_FLOAT_EQ(frame.image.depth.at<float>(2, 3), 0.5f + 0.11f);
  ASSERT_TRUE(frame.X_WC.has_value());
  EXPECT_NEAR(frame.X_WC->translation().z(), 0.6, 1e-12);
  EXPECT_EQ(*frame.options.method, Method::kTopDown);
  EXPECT_EQ(*frame.options.k, 3);
  EXPECT_EQ(*frame.options.seed, 0xffffffffffffffffULL);
  ASSERT_EQ(frame.options.target_mask.size(), cv::Size(4, 3));
  EXPECT_EQ(cv::countNonZero(frame.options.target_mask), 2);
  EXPECT_NE(frame.options.target_mask.at<uchar>(1, 1), 0);
  EXPECT_NE(frame.options.target_mask.at<uchar>(1, 2), 0);
}

}  // namespace
}  // namespace gads
