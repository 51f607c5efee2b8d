// Tests for the depth, intrinsics and pose readers/writers (depth_io.h):
// round trips, every rejection each reader can meet, and the real
// primesense frames under ../shared/data/real-depth.
#include "gads/core/depth_io.h"

#include <cmath>
#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include "gads/core/check.h"
#include "test_util.h"

namespace gads {
namespace {

// True when `text` contains `fragment` (prints both otherwise).
::testing::AssertionResult Contains(const std::string& text, const std::string& fragment) {
  if (text.find(fragment) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << fragment
                                       << "'";
}

// ------------------------------------------------------------- helpers --

void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  ASSERT_TRUE(out.good()) << path;
  out << bytes;
}

std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Little-endian bytes of a trivially copyable value (the test host is
// little-endian x86; checked below).
template <typename T>
std::string LE(T v) {
  std::string s(sizeof(T), '\0');
  std::memcpy(s.data(), &v, sizeof(T));
  return s;
}

template <typename T>
std::string Data(const std::vector<T>& values) {
  std::string s;
  for (T v : values) s += LE(v);
  return s;
}

// Builds a .npy file by hand: any version, any header dict text, any data.
std::string MakeNpy(const std::string& dict, const std::string& data, int major = 1) {
  std::string header = dict;
  const std::size_t prefix = major == 1 ? 10 : 12;
  const std::size_t unpadded = prefix + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = "\x93NUMPY";
  bytes.push_back(static_cast<char>(major));
  bytes.push_back('\0');
  if (major == 1) {
    bytes += LE(static_cast<std::uint16_t>(header.size()));
  } else {
    bytes += LE(static_cast<std::uint32_t>(header.size()));
  }
  return bytes + header + data;
}

std::string Dict(const std::string& descr, const std::string& shape,
                 const std::string& fortran = "False") {
  return "{'descr': '" + descr + "', 'fortran_order': " + fortran + ", 'shape': " + shape +
         ", }";
}

// Expects `fn` to throw InputError whose message contains every fragment.
template <typename Fn>
void ExpectInputError(Fn fn, const std::vector<std::string>& fragments) {
  try {
    fn();
    ADD_FAILURE() << "expected InputError containing '" << fragments.front() << "'";
  } catch (const InputError& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.find('\n'), std::string::npos) << "message is not one line: " << what;
    for (const auto& f : fragments) EXPECT_TRUE(Contains(what, f));
  }
}

cv::Mat ParseNpy(const std::string& bytes, const DepthReadOptions& options = {}) {
  return ParseNpyDepth(bytes, "depth.npy", options);
}

// A small depth map with a gradient of valid depths in [0.5, 1.5).
cv::Mat GradientDepth(int rows, int cols) {
  cv::Mat d(rows, cols, CV_32FC1);
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      d.at<float>(r, c) = 0.5f + 0.001f * static_cast<float>(r * cols + c) / 1.37f;
    }
  }
  return d;
}

double MaxAbsDiff(const cv::Mat& a, const cv::Mat& b) {
  return cv::norm(a, b, cv::NORM_INF);
}

TEST(DepthIoHostTest, HostIsLittleEndian) {
  // The hand-built .npy fixtures below assume it.
  const std::uint16_t probe = 1;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  ASSERT_EQ(first, 1);
}

// ------------------------------------------------------------- options --

TEST(DepthIoDepthReadOptionsTest, ValidatesScalesAndRange) {
  DepthReadOptions o;
  std::string error;
  EXPECT_TRUE(o.IsValid(&error));
  o.png_scale = 0;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_TRUE(Contains(error, "png_scale"));
  o = {};
  o.npy_uint16_scale = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_TRUE(Contains(error, "npy_uint16_scale"));
  o = {};
  o.range.z_max = o.range.z_min;
  EXPECT_FALSE(o.IsValid(&error));
  EXPECT_TRUE(Contains(error, "z_max"));
  ExpectInputError([&] { ParseNpy(MakeNpy(Dict("<f4", "(1, 1)"), LE(1.0f)), o); },
                   {"z_max"});
}

// ---------------------------------------------------------------- .npy --

TEST(DepthIoNpyTest, ParsesFloat32AllHeaderVersionsAndShapes) {
  const std::vector<float> v = {0.5f, 0.75f, 1.0f, 1.25f, 1.5f, 2.0f};
  for (int major : {1, 2, 3}) {
    for (const std::string shape : {"(2, 3)", "(2, 3, 1)", "(2,3,1)", "(1, 2, 3)"}) {
      SCOPED_TRACE("version " + std::to_string(major) + " shape " + shape);
      const cv::Mat d = ParseNpy(MakeNpy(Dict("<f4", shape), Data(v), major));
      ASSERT_EQ(d.type(), CV_32FC1);
      ASSERT_EQ(d.rows, 2);
      ASSERT_EQ(d.cols, 3);
      for (int i = 0; i < 6; ++i) EXPECT_EQ(d.at<float>(i / 3, i % 3), v[i]);
    }
  }
}

TEST(DepthIoNpyTest, ParsesHeaderKeysInAnyOrderWithDoubleQuotes) {
  const std::string dict = "{\"shape\": (1, 2), \"fortran_order\": False, \"descr\": \"<f4\"}";
  const cv::Mat d = ParseNpy(MakeNpy(dict, Data<float>({0.6f, 0.7f})));
  ASSERT_EQ(d.size(), cv::Size(2, 1));
  EXPECT_EQ(d.at<float>(0, 1), 0.7f);
}

TEST(DepthIoNpyTest, ParsesFloat64AndUint16WithScale) {
  const cv::Mat d64 = ParseNpy(MakeNpy(Dict("<f8", "(1, 3)"), Data<double>({0.5, 0.8, 1.1})));
  ASSERT_EQ(d64.type(), CV_32FC1);
  EXPECT_FLOAT_EQ(d64.at<float>(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(d64.at<float>(0, 1), 0.8f);
  EXPECT_FLOAT_EQ(d64.at<float>(0, 2), 1.1f);

  const std::string u16 = MakeNpy(Dict("<u2", "(1, 3)"),
                                  Data<std::uint16_t>({500, 1234, 0}));
  const cv::Mat mm = ParseNpy(u16);
  EXPECT_FLOAT_EQ(mm.at<float>(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(mm.at<float>(0, 1), 1.234f);
  EXPECT_EQ(mm.at<float>(0, 2), 0.0f);
  DepthReadOptions tenth_mm;
  tenth_mm.npy_uint16_scale = 1e-4;
  const cv::Mat scaled = ParseNpy(u16, tenth_mm);
  EXPECT_FLOAT_EQ(scaled.at<float>(0, 1), 0.1234f);
  // 500 * 1e-4 = 0.05 m is below the default z_min = 0.1 m: missing.
  EXPECT_EQ(scaled.at<float>(0, 0), 0.0f);
}

TEST(DepthIoNpyTest, InvalidDepthsBecomeMissing) {
  const float inf = std::numeric_limits<float>::infinity();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  DepthReadOptions o;
  o.range.z_min = 0.2;
  o.range.z_max = 2.0;
  const std::vector<float> v = {0.0f, nan, inf, -inf, -1.0f, 0.19f, 2.01f, 0.2f, 2.0f, 1.0f};
  const cv::Mat d = ParseNpy(MakeNpy(Dict("<f4", "(1, 10)"), Data(v)), o);
  for (int i = 0; i < 7; ++i) EXPECT_EQ(d.at<float>(0, i), 0.0f) << "index " << i;
  EXPECT_EQ(d.at<float>(0, 7), 0.2f);
  EXPECT_EQ(d.at<float>(0, 8), 2.0f);
  EXPECT_EQ(d.at<float>(0, 9), 1.0f);
  // float64 beyond float range is missing, not inf.
  const cv::Mat big = ParseNpy(MakeNpy(Dict("<f8", "(1, 1)"), LE(1e300)));
  EXPECT_EQ(big.at<float>(0, 0), 0.0f);
}

TEST(DepthIoNpyTest, RejectsBadMagic) {
  std::string bytes = MakeNpy(Dict("<f4", "(1, 1)"), LE(1.0f));
  bytes[1] = 'X';
  ExpectInputError([&] { ParseNpy(bytes); }, {"depth.npy", "bad magic"});
  ExpectInputError([&] { ParseNpy("PK\x03\x04"); }, {"depth.npy", "bad magic"});
  ExpectInputError([&] { ParseNpy(""); }, {"depth.npy", "bad magic"});
}

TEST(DepthIoNpyTest, RejectsUnsupportedVersion) {
  std::string bytes = MakeNpy(Dict("<f4", "(1, 1)"), LE(1.0f));
  bytes[6] = 4;
  ExpectInputError([&] { ParseNpy(bytes); }, {"depth.npy", "version 4.0"});
}

TEST(DepthIoNpyTest, RejectsTruncatedHeaderAndData) {
  const std::string full = MakeNpy(Dict("<f4", "(2, 3)"), Data<float>({1, 1, 1, 1, 1, 1}));
  ExpectInputError([&] { ParseNpy(full.substr(0, 9)); }, {"depth.npy", "truncated"});
  ExpectInputError([&] { ParseNpy(full.substr(0, 40)); },
                   {"depth.npy", "truncated .npy header"});
  ExpectInputError([&] { ParseNpy(full.substr(0, full.size() - 1)); },
                   {"depth.npy", "data is truncated", "23 bytes", "expected 24"});
  ExpectInputError([&] { ParseNpy(full.substr(0, full.size() - 24)); },
                   {"depth.npy", "data is truncated", "0 bytes"});
  ExpectInputError([&] { ParseNpy(full + "xx"); }, {"depth.npy", "2 unexpected bytes"});
}

TEST(DepthIoNpyTest, RejectsBigEndian) {
  for (const std::string d : {">f4", ">f8", ">u2"}) {
    ExpectInputError([&] { ParseNpy(MakeNpy(Dict(d, "(1, 1)"), std::string(8, '\0'))); },
                     {"depth.npy", "dtype '" + d + "' is big-endian",
                      "expected little-endian float32, float64 or uint16"});
  }
}

TEST(DepthIoNpyTest, RejectsOtherDtypes) {
  for (const std::string d : {"<i4", "|u1", "<i2", "<f2", "|b1", "<c8", "|u2", "<U8"}) {
    ExpectInputError([&] { ParseNpy(MakeNpy(Dict(d, "(1, 1)"), std::string(8, '\0'))); },
                     {"depth.npy", "dtype '" + d + "' is not supported"});
  }
  // Structured dtypes have a list as descr.
  ExpectInputError(
      [&] {
        ParseNpy(MakeNpy("{'descr': [('a', '<f4')], 'fortran_order': False, 'shape': (1, 1), }",
                         LE(1.0f)));
      },
      {"depth.npy", "descr", "structured"});
}

TEST(DepthIoNpyTest, RejectsWrongShapes) {
  const std::string expected = "expected a 2-D depth array (H, W), (H, W, 1) or (1, H, W), got ";
  ExpectInputError(
      [&] { ParseNpy(MakeNpy(Dict("<f4", "(2, 2, 3)"), std::string(48, '\0'))); },
      {"depth.npy", expected + "shape (2, 2, 3)"});
  ExpectInputError([&] { ParseNpy(MakeNpy(Dict("<f4", "(4,)"), std::string(16, '\0'))); },
                   {"depth.npy", expected + "shape (4,)"});
  ExpectInputError(
      [&] { ParseNpy(MakeNpy(Dict("<f4", "(1, 2, 2, 1)"), std::string(16, '\0'))); },
      {"depth.npy", expected + "shape (1, 2, 2, 1)"});
  // A stack of two frames is not one depth map (and no "channels" talk).
  try {
    ParseNpy(MakeNpy(Dict("<f4", "(2, 480, 640)"), ""));
    ADD_FAILURE() << "expected InputError";
  } catch (const InputError& e) {
    EXPECT_TRUE(Contains(e.what(), expected + "shape (2, 480, 640)"));
    EXPECT_EQ(std::string(e.what()).find("channels"), std::string::npos) << e.what();
    EXPECT_EQ(std::string(e.what()).find("depth_io.cc"), std::string::npos) << e.what();
    EXPECT_TRUE(Contains(e.where(), "depth_io.cc:"));
  }
  ExpectInputError([&] { ParseNpy(MakeNpy(Dict("<f4", "(0, 5)"), "")); },
                   {"depth.npy", "is empty"});
}

TEST(DepthIoNpyTest, RejectsFortranOrder) {
  ExpectInputError(
      [&] { ParseNpy(MakeNpy(Dict("<f4", "(2, 2)", "True"), std::string(16, '\0'))); },
      {"depth.npy", "fortran_order is True", "expected C order"});
}

TEST(DepthIoNpyTest, RejectsMalformedHeader) {
  const std::string data(4, '\0');
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"'descr': '<f4', 'fortran_order': False, 'shape': (1, 1)", "'{'"},
      {"{'descr': '<f4', 'fortran_order': False}", "missing key 'shape'"},
      {"{'fortran_order': False, 'shape': (1, 1)}", "missing key 'descr'"},
      {"{'descr': '<f4', 'shape': (1, 1)}", "missing key 'fortran_order'"},
      {"{'descr': '<f4', 'fortran_order': Nope, 'shape': (1, 1)}", "True or False"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': [1, 1]}", "tuple"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, -1)}", "non-negative integer"},
      {"{'descr': '<f4, 'fortran_order': False, 'shape': (1, 1)}", "malformed"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1), 'extra': 1}",
       "unknown header key 'extra'"},
      {"{'descr': '<f4' 'fortran_order': False, 'shape': (1, 1)}", "expected ','"},
      {"{'descr': '<f4', 'fortran_order': False, 'shape': (1, 1)} junk", "after the header"},
  };
  for (const auto& [dict, fragment] : cases) {
    SCOPED_TRACE(dict);
    ExpectInputError([&] { ParseNpy(MakeNpy(dict, data)); }, {"depth.npy", fragment});
  }
}

TEST(DepthIoNpyTest, WriteReadRoundTripIsExact) {
  const std::string path = testing::TempDir() + "/rt.npy";
  cv::Mat d = GradientDepth(7, 11);
  d.at<float>(3, 4) = 0.0f;  // missing stays missing
  WriteDepthMap(path, d);
  const std::string bytes = ReadBytes(path);
  // numpy-compatible header: v1.0, '<f4', shape (H, W), data 64-byte aligned.
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  EXPECT_TRUE(Contains(bytes, "'descr': '<f4'"));
  EXPECT_TRUE(Contains(bytes, "'shape': (7, 11)"));
  EXPECT_EQ((bytes.size() - 7 * 11 * 4) % 64, 0u);
  const cv::Mat back = ReadDepthMap(path, {});
  ASSERT_EQ(back.size(), d.size());
  EXPECT_EQ(MaxAbsDiff(back, d), 0.0);
}

TEST(DepthIoNpyTest, WriteHandlesNonContinuousInput) {
  const std::string path = testing::TempDir() + "/roi.npy";
  const cv::Mat big = GradientDepth(10, 10);
  const cv::Mat roi = big(cv::Rect(2, 3, 5, 4));
  ASSERT_FALSE(roi.isContinuous());
  WriteDepthMap(path, roi);
  EXPECT_EQ(MaxAbsDiff(ReadDepthMap(path, {}), roi), 0.0);
}

// ----------------------------------------------------------------- PNG --

TEST(DepthIoPngTest, RoundTripsAtMillimetrePrecision) {
  const std::string path = testing::TempDir() + "/rt.png";
  cv::Mat d = GradientDepth(6, 9);
  d.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(0, 1) = -1.0f;
  WriteDepthMap(path, d);
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(raw.at<std::uint16_t>(2, 3), std::lround(d.at<float>(2, 3) * 1000.0));
  const cv::Mat back = ReadDepthMap(path, {});
  ASSERT_EQ(back.type(), CV_32FC1);
  EXPECT_EQ(back.at<float>(0, 0), 0.0f);
  EXPECT_EQ(back.at<float>(0, 1), 0.0f);
  for (int r = 0; r < d.rows; ++r) {
    for (int c = (r == 0 ? 2 : 0); c < d.cols; ++c) {
      EXPECT_NEAR(back.at<float>(r, c), d.at<float>(r, c), 0.5e-3 + 1e-6);
    }
  }
}

TEST(DepthIoPngTest, AppliesPngScaleAndClampsOnWrite) {
  const std::string path = testing::TempDir() + "/scaled.png";
  cv::Mat raw(1, 3, CV_16UC1);
  raw.at<std::uint16_t>(0, 0) = 5000;
  raw.at<std::uint16_t>(0, 1) = 12345;
  raw.at<std::uint16_t>(0, 2) = 0;
  ASSERT_TRUE(cv::imwrite(path, raw));
  DepthReadOptions o;
  o.png_scale = 1e-4;  // 0.1 mm units
  const cv::Mat d = ReadDepthMap(path, o);
  EXPECT_FLOAT_EQ(d.at<float>(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(d.at<float>(0, 1), 1.2345f);
  EXPECT_EQ(d.at<float>(0, 2), 0.0f);

  cv::Mat far(1, 1, CV_32FC1, cv::Scalar(100.0));
  WriteDepthMap(path, far);
  EXPECT_EQ(cv::imread(path, cv::IMREAD_UNCHANGED).at<std::uint16_t>(0, 0), 65535);
}

TEST(DepthIoPngTest, Rejects8BitAndMultiChannel) {
  const std::string dir = testing::TempDir();
  const std::string p8 = dir + "/gray8.png";
  ASSERT_TRUE(cv::imwrite(p8, cv::Mat(4, 4, CV_8UC1, cv::Scalar(100))));
  ExpectInputError([&] { ReadDepthMap(p8, {}); },
                   {p8, "expected a 16-bit single-channel PNG", "8-bit"});
  const std::string p3 = dir + "/rgb16.png";
  ASSERT_TRUE(cv::imwrite(p3, cv::Mat(4, 4, CV_16UC3, cv::Scalar(1000, 1000, 1000))));
  ExpectInputError([&] { ReadDepthMap(p3, {}); },
                   {p3, "expected a 16-bit single-channel PNG", "3 channels"});
  const std::string prgb8 = dir + "/rgb8.png";
  ASSERT_TRUE(cv::imwrite(prgb8, cv::Mat(4, 4, CV_8UC3, cv::Scalar(1, 2, 3))));
  ExpectInputError([&] { ReadDepthMap(prgb8, {}); },
                   {prgb8, "expected a 16-bit single-channel PNG"});
}

TEST(DepthIoPngTest, RejectsMissingAndCorruptFiles) {
  const std::string dir = testing::TempDir();
  ExpectInputError([&] { ReadDepthMap(dir + "/nope.png", {}); },
                   {dir + "/nope.png", "cannot open"});
  const std::string bad = dir + "/garbage.png";
  WriteBytes(bad, "this is not a png");
  ExpectInputError([&] { ReadDepthMap(bad, {}); }, {bad, "cannot decode"});
}

// cv::imread picks a decoder by content: a file named .png with "DICM" at
// offset 128 went to GDCM's DICOM decoder, which aborted the process on an
// assertion (found by tests/fuzz, depth_png; the reproducer is
// tests/fuzz/regressions/depth_png/). Files are now decoded only by the
// codec their extension names, and only when they start with its signature.
TEST(DepthIoImageSignatureTest, ContentMustMatchTheExtension) {
  const std::string dir = testing::TempDir();
  const std::string dicom = dir + "/dicom.png";
  WriteBytes(dicom, std::string(128, '\0') + "DICM" + std::string(16, '\0'));
  ExpectInputError([&] { ReadDepthMap(dicom, {}); },
                   {dicom, "cannot decode image: not a PNG file"});
  // Valid images under another format's name.
  const std::string tif = dir + "/sig.tif", png = dir + "/sig.png", exr = dir + "/sig.exr";
  WriteDepthMap(tif, GradientDepth(3, 4));
  WriteDepthMap(png, GradientDepth(3, 4));
  WriteDepthMap(exr, GradientDepth(3, 4));
  const std::string tif_as_png = dir + "/tif_named.png", png_as_tif = dir + "/png_named.tif",
                    tif_as_exr = dir + "/tif_named.exr", exr_as_tiff = dir + "/exr_named.tiff";
  WriteBytes(tif_as_png, ReadBytes(tif));
  WriteBytes(png_as_tif, ReadBytes(png));
  WriteBytes(tif_as_exr, ReadBytes(tif));
  WriteBytes(exr_as_tiff, ReadBytes(exr));
  ExpectInputError([&] { ReadDepthMap(tif_as_png, {}); }, {tif_as_png, "not a PNG file"});
  ExpectInputError([&] { ReadDepthMap(png_as_tif, {}); }, {png_as_tif, "not a TIFF file"});
  ExpectInputError([&] { ReadDepthMap(tif_as_exr, {}); }, {tif_as_exr, "not an OpenEXR file"});
  ExpectInputError([&] { ReadDepthMap(exr_as_tiff, {}); }, {exr_as_tiff, "not a TIFF file"});
  // Shorter than any signature.
  const std::string tiny = dir + "/tiny.exr";
  WriteBytes(tiny, "v/");
  ExpectInputError([&] { ReadDepthMap(tiny, {}); }, {tiny, "not an OpenEXR file"});
  // The files under their own names still read.
  EXPECT_EQ(ReadDepthMap(tif, {}).size(), cv::Size(4, 3));
  EXPECT_EQ(ReadDepthMap(png, {}).size(), cv::Size(4, 3));
  EXPECT_EQ(ReadDepthMap(exr, {}).size(), cv::Size(4, 3));
}

// libpng allocates what a chunk's length declares before reading it: a
// 50-byte PNG whose tEXt chunk declared 1.9 GB allocated 1.9 GB (found by
// tests/fuzz, depth_png). Every chunk length must fit in the file now.
TEST(DepthIoPngTest, ChunkLengthsMustFitTheFile) {
  const std::string dir = testing::TempDir();
  const std::string good = dir + "/chunks.png";
  WriteDepthMap(good, GradientDepth(3, 4));
  const std::string bytes = ReadBytes(good);
  ASSERT_EQ(bytes.substr(12, 4), "IHDR");
  // IHDR's length (bytes 8..11, 13) declaring 0x7265_65d6 bytes.
  std::string huge = bytes;
  huge.replace(8, 4, "\x72\x65\x65\xd6");
  const std::string huge_path = dir + "/huge_chunk.png";
  WriteBytes(huge_path, huge);
  ExpectInputError([&] { ReadDepthMap(huge_path, {}); },
                   {huge_path, "corrupt PNG: chunk 'IHDR' at byte 8 declares 1919247830 data bytes"});
  // Truncated inside a chunk.
  const std::string cut_path = dir + "/cut.png";
  WriteBytes(cut_path, bytes.substr(0, bytes.size() - 20));
  ExpectInputError([&] { ReadDepthMap(cut_path, {}); }, {cut_path, "corrupt PNG: chunk"});
  // IHDR declaring more pixels than GADS reads (libpng and OpenCV would
  // allocate by it), or none.
  std::string wide = bytes;
  wide.replace(16, 8, std::string("\0\0\x20\x01\0\0\x20\0", 8));  // 8193 x 8192
  const std::string wide_path = dir + "/wide.png";
  WriteBytes(wide_path, wide);
  ExpectInputError([&] { ReadDepthMap(wide_path, {}); },
                   {wide_path, "8193 x 8192 pixels is more than the 67108864 (8192 x 8192)"});
  std::string empty = bytes;
  empty.replace(16, 4, std::string(4, '\0'));
  const std::string empty_path = dir + "/empty.png";
  WriteBytes(empty_path, empty);
  ExpectInputError([&] { ReadDepthMap(empty_path, {}); }, {empty_path, "size 0 x 3"});
  // Bytes after IEND are not chunks.
  const std::string tail_path = dir + "/tail.png";
  WriteBytes(tail_path, bytes + "\xff\xff\xff\xffjunk");
  EXPECT_EQ(ReadDepthMap(tail_path, {}).size(), cv::Size(4, 3));
}

// ----------------------------------------------------------- TIFF / EXR --

TEST(DepthIoFloatImageTest, TiffAndExrRoundTripExactly) {
  cv::Mat d = GradientDepth(5, 8);
  d.at<float>(1, 1) = 0.0f;
  for (const std::string ext : {".tif", ".tiff", ".exr", ".TIF"}) {
    SCOPED_TRACE(ext);
    const std::string path = testing::TempDir() + "/rt" + ext;
    WriteDepthMap(path, d);
    const cv::Mat back = ReadDepthMap(path, {});
    ASSERT_EQ(back.type(), CV_32FC1);
    ASSERT_EQ(back.size(), d.size());
    EXPECT_EQ(MaxAbsDiff(back, d), 0.0);
  }
}

// OpenEXR allocates what an attribute's size declares (a 1 KB file made it
// allocate 1.6 GB) and reads the standard types by their layout whatever
// size they declare (found by tests/fuzz, depth_exr). The header is walked
// first: sizes must fit the file and match their type.
TEST(DepthIoFloatImageTest, ExrAttributeSizesMustBeTruthful) {
  const std::string dir = testing::TempDir();
  const std::string good = dir + "/attrs.exr";
  WriteDepthMap(good, GradientDepth(3, 4));
  const std::string bytes = ReadBytes(good);
  const auto size_at = [&](const std::string& name_and_type) {
    const std::size_t at = bytes.find(name_and_type);
    EXPECT_NE(at, std::string::npos) << name_and_type;
    return at + name_and_type.size();
  };
  const std::size_t window = size_at(std::string("dataWindow\0box2i\0", 17));
  const std::size_t channels = size_at(std::string("channels\0chlist\0", 16));
  struct Case {
    std::size_t at;
    std::string size_le;
    std::string expect;
  };
  for (const Case& c : {
           Case{window, std::string("\x0e\0\0\0", 4),
                "'dataWindow' (box2i) declares 14 bytes; the type has 16"},
           Case{channels, std::string("\xff\xff\xff\x7f", 4),
                "'channels' (chlist) declares 2147483647 bytes, only"},
           Case{channels, std::string("\x12\0\0\0", 4),
                "'channels' (chlist) declares 18 bytes that its channels overrun"},
       }) {
    std::string bad = bytes;
    bad.replace(c.at, 4, c.size_le);
    const std::string path = dir + "/bad_attr.exr";
    WriteBytes(path, bad);
    ExpectInputError([&] { ReadDepthMap(path, {}); }, {path, "corrupt OpenEXR header", c.expect});
  }
  // A dataWindow of 9000 x 9000 pixels (xMax, yMax = 8999).
  std::string big = bytes;
  big.replace(window + 4 + 8, 8, std::string("\x27\x23\0\0\x27\x23\0\0", 8));
  const std::string big_path = dir + "/big_window.exr";
  WriteBytes(big_path, big);
  ExpectInputError([&] { ReadDepthMap(big_path, {}); },
                   {big_path, "9000 x 9000 pixels is more than the 67108864"});
  EXPECT_EQ(ReadDepthMap(good, {}).size(), cv::Size(4, 3));
}

TEST(DepthIoFloatImageTest, SanitizesInvalidDepths) {
  const std::string path = testing::TempDir() + "/bad.tif";
  cv::Mat d(1, 4, CV_32FC1);
  d.at<float>(0, 0) = std::numeric_limits<float>::quiet_NaN();
  d.at<float>(0, 1) = std::numeric_limits<float>::infinity();
  d.at<float>(0, 2) = 7.0f;  // beyond default z_max = 5 m
  d.at<float>(0, 3) = 0.9f;
  WriteDepthMap(path, d);
  const cv::Mat back = ReadDepthMap(path, {});
  EXPECT_EQ(back.at<float>(0, 0), 0.0f);
  EXPECT_EQ(back.at<float>(0, 1), 0.0f);
  EXPECT_EQ(back.at<float>(0, 2), 0.0f);
  EXPECT_EQ(back.at<float>(0, 3), 0.9f);
}

TEST(DepthIoFloatImageTest, RejectsNonFloatOrMultiChannel) {
  const std::string dir = testing::TempDir();
  const std::string t16 = dir + "/u16.tif";
  ASSERT_TRUE(cv::imwrite(t16, cv::Mat(3, 3, CV_16UC1, cv::Scalar(700))));
  ExpectInputError([&] { ReadDepthMap(t16, {}); },
                   {t16, "expected a 32-bit float single-channel image", "16-bit unsigned"});
  const std::string e3 = dir + "/rgb.exr";
  setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
  ASSERT_TRUE(cv::imwrite(e3, cv::Mat(3, 3, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5))));
  ExpectInputError([&] { ReadDepthMap(e3, {}); },
                   {e3, "expected a 32-bit float single-channel image", "3 channels"});
  const std::string t64 = dir + "/f64.tiff";
  ASSERT_TRUE(cv::imwrite(t64, cv::Mat(3, 3, CV_64FC1, cv::Scalar(0.5))));
  ExpectInputError([&] { ReadDepthMap(t64, {}); }, {t64, "64-bit float"});
}

TEST(DepthIoDepthMapTest, RejectsUnknownExtensionsAndBadWriteInput) {
  const std::string dir = testing::TempDir();
  const std::string jpg = dir + "/depth.jpg";
  WriteBytes(jpg, "x");
  ExpectInputError([&] { ReadDepthMap(jpg, {}); },
                   {jpg, "unknown depth file extension '.jpg'", ".npy"});
  ExpectInputError([&] { WriteDepthMap(dir + "/d.bmp", GradientDepth(2, 2)); },
                   {"d.bmp", "unknown depth file extension"});
  ExpectInputError([&] { WriteDepthMap(dir + "/d.npy", cv::Mat(2, 2, CV_64FC1)); },
                   {"d.npy", "CV_32FC1"});
  ExpectInputError([&] { WriteDepthMap(dir + "/d.npy", cv::Mat()); }, {"d.npy"});
  ExpectInputError([&] { WriteDepthMap(dir + "/no/such/dir/d.npy", GradientDepth(2, 2)); },
                   {"d.npy", "cannot open"});
  ExpectInputError([&] { ReadDepthMap(dir + "/missing.npy", {}); },
                   {"missing.npy", "cannot open"});
}

// ---------------------------------------------------------- intrinsics --

CameraIntrinsics SomeIntrinsics() {
  CameraIntrinsics k;
  k.fx = 525.123456789;
  k.fy = 524.987654321;
  k.cx = 319.5;
  k.cy = 239.1;
  k.width = 640;
  k.height = 480;
  return k;
}

TEST(DepthIoIntrinsicsTest, WriteReadRoundTripIsExact) {
  const std::string path = testing::TempDir() + "/k.json";
  const CameraIntrinsics k = SomeIntrinsics();
  WriteIntrinsics(path, k);
  EXPECT_EQ(ReadIntrinsics(path), k);
  EXPECT_TRUE(Contains(ReadBytes(path), "\"cy\": 239.1"));
}

TEST(DepthIoIntrinsicsTest, ReadsPlainAndBerkeleyKeys) {
  const std::string dir = testing::TempDir();
  WriteBytes(dir + "/plain.json",
             R"({"fx": 500, "fy": 501.5, "cx": 159.5, "cy": 119.5, "width": 320,
                 "height": 240, "comment": "ignored"})");
  const CameraIntrinsics a = ReadIntrinsics(dir + "/plain.json");
  EXPECT_EQ(a.fx, 500.0);
  EXPECT_EQ(a.fy, 501.5);
  EXPECT_EQ(a.cx, 159.5);
  EXPECT_EQ(a.cy, 119.5);
  EXPECT_EQ(a.width, 320);
  EXPECT_EQ(a.height, 240);

  WriteBytes(dir + "/cam.intr",
             R"({"_cy": 119.5, "_cx": 159.5, "_fy": 501.5, "_height": 240, "_fx": 500.0,
                 "_width": 320.0, "_skew": 0.0, "_K": 0, "_frame": "cam"})");
  EXPECT_EQ(ReadIntrinsics(dir + "/cam.intr"), a);
}

TEST(DepthIoIntrinsicsTest, RejectsMissingKeys) {
  const std::string dir = testing::TempDir();
  const std::string p = dir + "/nocy.json";
  WriteBytes(p, R"({"fx": 500, "fy": 500, "cx": 10, "width": 20, "height": 20})");
  ExpectInputError([&] { ReadIntrinsics(p); }, {p, "missing key 'cy'"});
  const std::string b = dir + "/nowidth.intr";
  WriteBytes(b, R"({"_fx": 500, "_fy": 500, "_cx": 10, "_cy": 10, "_height": 20})");
  ExpectInputError([&] { ReadIntrinsics(b); }, {b, "missing key '_width'"});
  const std::string none = dir + "/none.json";
  WriteBytes(none, R"({"focal": 500})");
  ExpectInputError([&] { ReadIntrinsics(none); }, {none, "missing key 'fx'"});
}

TEST(DepthIoIntrinsicsTest, RejectsInvalidValues) {
  const std::string dir = testing::TempDir();
  struct Case {
    std::string json, fragment;
  };
  const std::vector<Case> cases = {
      {R"({"fx": 0, "fy": 500, "cx": 10, "cy": 10, "width": 20, "height": 20})", "fx = 0"},
      {R"({"fx": -5, "fy": 500, "cx": 10, "cy": 10, "width": 20, "height": 20})", "fx = -5"},
      {R"({"fx": 5, "fy": 0, "cx": 10, "cy": 10, "width": 20, "height": 20})", "fy = 0"},
      {R"({"fx": 5, "fy": 5, "cx": 20, "cy": 10, "width": 20, "height": 20})", "cx = 20"},
      {R"({"fx": 5, "fy": 5, "cx": -1, "cy": 10, "width": 20, "height": 20})", "cx = -1"},
      {R"({"fx": 5, "fy": 5, "cx": 10, "cy": 25, "width": 20, "height": 20})", "cy = 25"},
      {R"({"fx": 5, "fy": 5, "cx": 10, "cy": 10, "width": 0, "height": 20})", "width = 0"},
      {R"({"fx": 5, "fy": 5, "cx": 10, "cy": 10, "width": 20.5, "height": 20})",
       "'width' = 20.5 must be an integer"},
      {R"({"fx": "five", "fy": 5, "cx": 10, "cy": 10, "width": 20, "height": 20})",
       "'fx' must be a number"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].json);
    const std::string p = dir + "/k" + std::to_string(i) + ".json";
    WriteBytes(p, cases[i].json);
    ExpectInputError([&] { ReadIntrinsics(p); }, {p, cases[i].fragment});
  }
}

TEST(DepthIoIntrinsicsTest, RejectsBadJsonAndMissingFile) {
  const std::string dir = testing::TempDir();
  const std::string trunc = dir + "/trunc.json";
  WriteBytes(trunc, R"({"fx": 500, "fy": )");
  ExpectInputError([&] { ReadIntrinsics(trunc); }, {trunc, "JSON"});
  const std::string list = dir + "/list.json";
  WriteBytes(list, "[1, 2, 3]");
  ExpectInputError([&] { ReadIntrinsics(list); }, {list, "JSON object"});
  const std::string empty = dir + "/empty.json";
  WriteBytes(empty, "  \n");
  ExpectInputError([&] { ReadIntrinsics(empty); }, {empty, "empty"});
  ExpectInputError([&] { ReadIntrinsics(dir + "/absent.json"); }, {"absent.json", "cannot open"});
  CameraIntrinsics bad = SomeIntrinsics();
  bad.fx = -1;
  ExpectInputError([&] { WriteIntrinsics(dir + "/bad.json", bad); }, {"fx"});
}

// --------------------------------------------------------------- poses --

Pose SomePose() {
  return MakePose(Eigen::Vector3d(0.21, -0.034, 0.87),
                  Eigen::Quaterniond(Eigen::AngleAxisd(2.9, Eigen::Vector3d(0.2, 1.0, 0.3)
                                                                 .normalized())));
}

TEST(DepthIoPoseTest, JsonRoundTripIsExact) {
  const std::string path = testing::TempDir() + "/pose.json";
  const Pose X = SomePose();
  WritePose(path, X);
  const Pose back = ReadPose(path);
  EXPECT_LT((back.matrix() - X.matrix()).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_TRUE(Contains(ReadBytes(path), "\"quaternion_wxyz\""));
}

TEST(DepthIoPoseTest, ReadsTranslationQuaternionAndMatrix) {
  const std::string dir = testing::TempDir();
  // 90 degrees about z: q = (cos 45, 0, 0, sin 45).
  WriteBytes(dir + "/tq.json",
             R"({"translation": [1, 2, 3], "quaternion_wxyz": [0.70710678, 0, 0, 0.70710678]})");
  const Pose a = ReadPose(dir + "/tq.json");
  EXPECT_TRUE(a.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_LT((a.linear() * Eigen::Vector3d::UnitX() - Eigen::Vector3d::UnitY()).norm(), 1e-7);
  WriteBytes(dir + "/m.json",
             R"({"matrix": [[0, -1, 0, 1], [1, 0, 0, 2], [0, 0, 1, 3], [0, 0, 0, 1]]})");
  const Pose b = ReadPose(dir + "/m.json");
  EXPECT_LT((a.matrix() - b.matrix()).cwiseAbs().maxCoeff(), 1e-7);
  EXPECT_TRUE(IsRigid(b, 1e-12));
}

TEST(DepthIoPoseTest, RejectsNonRigidMatrix) {
  const std::string dir = testing::TempDir();
  struct Case {
    std::string json, fragment;
  };
  const std::vector<Case> cases = {
      {R"({"matrix": [[2, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "is not a rotation"},
      {R"({"matrix": [[1, 0.1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "is not a rotation"},
      {R"({"matrix": [[-1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "reflection"},
      {R"({"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 1, 1]]})",
       "row 3 must be [0, 0, 0, 1]"},
      {R"({"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]]})", "4 rows of 4"},
      {R"({"matrix": [[1, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]})",
       "'matrix[0]' must be a list of 4"},
      {R"({"translation": [1, 2, 3], "quaternion_wxyz": [2, 0, 0, 0]})", "norm 2"},
      {R"({"translation": [1, 2], "quaternion_wxyz": [1, 0, 0, 0]})",
       "'translation' must be a list of 3"},
      {R"({"translation": [1, 2, 3]})", "missing key 'quaternion_wxyz'"},
      {R"({"quaternion_wxyz": [1, 0, 0, 0]})",
       "missing key 'position' (or its synonym 'translation')"},
      {R"({"position": [1, 2, 3]})", "missing key"},
      {R"({"translation": [1, "a", 3], "quaternion_wxyz": [1, 0, 0, 0]})", "element 1"},
      {R"({"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]],
           "translation": [1, 2, 3], "quaternion_wxyz": [1, 0, 0, 0]})",
       "exactly one form"},
      {R"({"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], )", "JSON"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].json);
    const std::string p = dir + "/p" + std::to_string(i) + ".json";
    WriteBytes(p, cases[i].json);
    ExpectInputError([&] { ReadPose(p); }, {p, cases[i].fragment});
  }
}

std::string TfText(const std::string& from, const std::string& to, const Pose& X) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(6);
  s << from << "\n" << to << "\n";
  s << X.translation().x() << " " << X.translation().y() << " " << X.translation().z() << "\n";
  for (int r = 0; r < 3; ++r) {
    s << X.linear()(r, 0) << " " << X.linear()(r, 1) << " " << X.linear()(r, 2) << "\n";
  }
  return s.str();
}

TEST(DepthIoPoseTest, ReadsBerkeleyTfBothDirections) {
  const std::string dir = testing::TempDir();
  const Pose X_WC = SomePose();
  // Camera -> world (as the primesense files): the file holds X_WC.
  WriteBytes(dir + "/cam_to_world.tf", TfText("camera", "world", X_WC));
  const Pose a = ReadPose(dir + "/cam_to_world.tf");
  EXPECT_LT((a.matrix() - X_WC.matrix()).cwiseAbs().maxCoeff(), 2e-6);
  EXPECT_TRUE(IsRigid(a));  // re-orthonormalised despite 6 printed decimals
  // World -> camera: the file holds X_CW; the reader inverts it.
  WriteBytes(dir + "/world_to_cam.tf", TfText("world", "camera", X_WC.inverse()));
  const Pose b = ReadPose(dir + "/world_to_cam.tf");
  EXPECT_LT((b.matrix() - X_WC.matrix()).cwiseAbs().maxCoeff(), 5e-6);
  // Blank lines and CRLF are tolerated; the extension is case-insensitive.
  std::string crlf;
  for (char c : "\n" + TfText("camera", "world", X_WC) + "\n\n") {
    if (c == '\n') crlf += "\r";
    if (c != '\0') crlf += c;
  }
  WriteBytes(dir + "/crlf.TF", crlf);
  EXPECT_LT((ReadPose(dir + "/crlf.TF").matrix() - a.matrix()).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(DepthIoPoseTest, RejectsMalformedTf) {
  const std::string dir = testing::TempDir();
  const std::string good = TfText("camera", "world", SomePose());
  std::vector<std::string> lines;
  std::istringstream in(good);
  for (std::string l; std::getline(in, l);) lines.push_back(l);
  auto join = [](const std::vector<std::string>& ls) {
    std::string s;
    for (const auto& l : ls) s += l + "\n";
    return s;
  };
  struct Case {
    std::string text, fragment;
  };
  std::vector<Case> cases;
  cases.push_back({"", "got 0"});
  cases.push_back({join({lines[0], lines[1], lines[2], lines[3], lines[4]}), "got 5"});
  cases.push_back({good + "1 2 3\n", "got 7"});
  cases.push_back({join({lines[0], lines[1], "0.1 0.2", lines[3], lines[4], lines[5]}),
                   "line 3 (translation): expected 3 numbers, got 2"});
  cases.push_back({join({lines[0], lines[1], "0.1 zero 0.3", lines[3], lines[4], lines[5]}),
                   "'zero' is not a finite number"});
  cases.push_back({join({lines[0], lines[1], lines[2], lines[3], "1 0 0 0", lines[5]}),
                   "line 5 (rotation row 2): expected 3 numbers, got 4"});
  cases.push_back({join({lines[0], lines[1], lines[2], "1 0 0", "0 1 0", "0 0 1.1"}),
                   "not a rotation"});
  cases.push_back({join({lines[0], lines[1], lines[2], "1 0 0", "0 1 0", "0 0 -1"}),
                   "reflection"});
  cases.push_back({join({"my camera", lines[1], lines[2], lines[3], lines[4], lines[5]}),
                   "line 1 (from-frame): expected a single frame name"});
  cases.push_back({join({lines[0], lines[1], lines[2], "1 0 0", "0 1 0", "0 0 nan"}),
                   "not a finite number"});
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].text);
    const std::string p = dir + "/bad" + std::to_string(i) + ".tf";
    WriteBytes(p, cases[i].text);
    ExpectInputError([&] { ReadPose(p); }, {p, cases[i].fragment});
  }
  ExpectInputError([&] { ReadPose(dir + "/absent.tf"); }, {"absent.tf", "cannot open"});
}

// ------------------------------------------------- user-facing messages --

// The message of the InputError `fn` throws ("" when none).
template <typename Fn>
InputError ErrorOf(Fn fn) {
  try {
    fn();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "expected an InputError";
  return InputError("");
}

TEST(DepthIoMessageTest, ADirectoryIsNamedAsOne) {
  const std::string dir = testing::TempDir() + "/a_dir.npy";
  std::filesystem::create_directories(dir);
  ExpectInputError([&] { ReadDepthMap(dir, {}); }, {dir, "is a directory; expected a file"});
  const std::string png = testing::TempDir() + "/a_dir.png";
  std::filesystem::create_directories(png);
  ExpectInputError([&] { ReadDepthMap(png, {}); }, {png, "is a directory"});
  ExpectInputError([&] { ReadIntrinsics(dir); }, {dir, "is a directory"});
  ExpectInputError([&] { ReadPose(dir); }, {dir, "is a directory"});
  const InputError e = ErrorOf([&] { ReadIntrinsics(dir); });
  EXPECT_EQ(std::string(e.what()).find("empty"), std::string::npos) << e.what();
}

TEST(DepthIoMessageTest, BadJsonNamesLineAndColumnWithoutSourceLocation) {
  const std::string p = testing::TempDir() + "/bad_line.json";
  // Line 3, column 9 is the ',' where a value should be.
  WriteBytes(p, "{\n  \"fx\": 500,\n  \"fy\": ,\n  \"cx\": 1\n}\n");
  const InputError e = ErrorOf([&] { ReadIntrinsics(p); });
  const std::string what = e.what();
  EXPECT_TRUE(Contains(what, p + ": invalid JSON at line 3, column 9: "));
  EXPECT_EQ(what.find("parseMap"), std::string::npos) << what;
  EXPECT_EQ(what.find("json.exception"), std::string::npos) << what;
  EXPECT_EQ(what.find("depth_io.cc"), std::string::npos) << what;
  // Poses go through the same JSON reader.
  WriteBytes(p, "{\"position\": [1, 2, 3],\n \"quaternion_wxyz\": [1, 0, 0 0]}");
  ExpectInputError([&] { ReadPose(p); }, {p, "invalid JSON at line 2, column 30"});
  // A missing key's error keeps the location apart for --verbose.
  const InputError missing = ErrorOf([] { ParseIntrinsics("{\"fx\": 1}", "k.json"); });
  EXPECT_EQ(std::string(missing.what()), "k.json: missing key 'fy'");
  EXPECT_TRUE(Contains(missing.Describe(true), "depth_io.cc:"));
}

// ------------------------------------------------------------ depth units --

TEST(DepthIoUnitsTest, FloatMillimetresAreRejectedWithTheScaleHint) {
  const std::string dir = testing::TempDir();
  cv::Mat mm(6, 8, CV_32FC1, cv::Scalar(812.0f));
  mm.at<float>(0, 0) = 0.0f;  // missing pixels do not count
  mm.at<float>(0, 1) = std::numeric_limits<float>::quiet_NaN();
  WriteDepthMap(dir + "/mm.npy", mm);
  WriteDepthMap(dir + "/mm.tif", mm);
  for (const std::string name : {"mm.npy", "mm.tif"}) {
    SCOPED_TRACE(name);
    const InputError e = ErrorOf([&] { ReadDepthMap(dir + "/" + name, {}); });
    EXPECT_TRUE(Contains(e.what(), dir + "/" + name + ": depth looks like millimetres (median "
                                                      "812.0 'm'): use --depth-scale 0.001"));
    // The scale reads them as metres.
    DepthReadOptions o;
    o.float_scale = 0.001;
    const cv::Mat m = ReadDepthMap(dir + "/" + name, o);
    EXPECT_NEAR(m.at<float>(3, 3), 0.812f, 1e-6);
    EXPECT_EQ(m.at<float>(0, 0), 0.0f);
  }
  // A 16-bit PNG read with scale 1 (millimetres as metres) too.
  cv::Mat png_mm(4, 4, CV_16UC1, cv::Scalar(650));
  ASSERT_TRUE(cv::imwrite(dir + "/mm16.png", png_mm));
  DepthReadOptions unit;
  unit.png_scale = 1.0;
  ExpectInputError([&] { ReadDepthMap(dir + "/mm16.png", unit); },
                   {"mm16.png", "depth looks like millimetres (median 650.0 'm')"});
  EXPECT_NEAR(ReadDepthMap(dir + "/mm16.png", {}).at<float>(1, 1), 0.65f, 1e-6);
}

TEST(DepthIoUnitsTest, TheMillimetreRuleUsesTheMedianAndTheRange) {
  cv::Mat d(10, 10, CV_32FC1, cv::Scalar(0.8f));
  DepthRange range;
  EXPECT_FALSE(LooksLikeMillimetres(d, range).has_value());
  // A few far outliers do not move the median.
  d.rowRange(0, 4).setTo(900.0f);
  EXPECT_FALSE(LooksLikeMillimetres(d, range).has_value());
  d.rowRange(0, 6).setTo(900.0f);
  ASSERT_TRUE(LooksLikeMillimetres(d, range).has_value());
  EXPECT_EQ(*LooksLikeMillimetres(d, range), 900.0);
  // 25 m is implausible at the default z_max (5 m) but not with z_max 30 m.
  d.setTo(25.0f);
  EXPECT_TRUE(LooksLikeMillimetres(d, range).has_value());
  range.z_max = 30.0;
  EXPECT_FALSE(LooksLikeMillimetres(d, range).has_value());
  EXPECT_FALSE(LooksLikeMillimetres(cv::Mat::zeros(3, 3, CV_32FC1), range).has_value());
  EXPECT_EQ(MillimetreHint(812.0, "fix it"), "depth looks like millimetres (median 812.0 'm'): fix it");
}

// Every unit mistake seen in practice names the unit and the factor for the scale.
TEST(DepthIoUnitsTest, OtherUnitsAreNamedWithTheFactor) {
  const std::string dir = testing::TempDir();
  struct Case {
    float value;          // as written to a float .npy, read at scale 1 (or 0.001 below)
    const char* expected;
  };
  for (const Case& c : {Case{80.0f, "depth looks like centimetres (median 80.0 'm', outside the valid range): "
                                    "multiply the depth scale (metres per depth unit) by 0.01"},
                        Case{7000.0f, "depth looks like 0.1 mm units (median 7000.0 'm'"}}) {
    SCOPED_TRACE(c.expected);
    WriteDepthMap(dir + "/u.npy", cv::Mat(6, 8, CV_32FC1, cv::Scalar(c.value)));
    ExpectInputError([&] { ReadDepthMap(dir + "/u.npy", {}); }, {"u.npy", c.expected});
  }
  // Metres read as millimetres (scale 0.001 on a file in metres): 1000 times too near.
  WriteDepthMap(dir + "/m.npy", cv::Mat(6, 8, CV_32FC1, cv::Scalar(0.8f)));
  DepthReadOptions milli;
  milli.float_scale = 0.001;
  ExpectInputError([&] { ReadDepthMap(dir + "/m.npy", milli); },
                   {"depth looks like metres read as millimetres (median 0.0008 'm'", "by 1000"});
  // A 16-bit PNG in 0.1 mm read as millimetres lands at 7 m: too far, but a far scene might
  // be so too, so it is read, and the scene's no_table message gives the hint.
  ASSERT_TRUE(cv::imwrite(dir + "/tenth.png", cv::Mat(48, 64, CV_16UC1, cv::Scalar(7000))));
  DepthImage image;
  image.depth = ReadDepthMap(dir + "/tenth.png", {});
  image.intrinsics.fx = image.intrinsics.fy = 50.0;
  image.intrinsics.width = 64;
  image.intrinsics.height = 48;
  image.intrinsics.cx = 31.5;
  image.intrinsics.cy = 23.5;
  const std::optional<DepthUnitMistake> raw =
      GuessDepthUnitMistake(cv::Mat(48, 64, CV_32FC1, cv::Scalar(7.0f)), DepthRange{});
  ASSERT_TRUE(raw.has_value());
  EXPECT_EQ(raw->factor, 0.1);
  EXPECT_EQ(raw->unit, "0.1 mm units read as millimetres");
  // Plausible depths and a few far pixels are no mistake.
  cv::Mat fine(10, 10, CV_32FC1, cv::Scalar(0.8f));
  fine.rowRange(0, 3).setTo(9.0f);
  EXPECT_FALSE(GuessDepthUnitMistake(fine, DepthRange{}).has_value());
}

// ------------------------------------------------------- intrinsics forms --

// The primesense-like intrinsics of the forms below.
CameraIntrinsics FormIntrinsics() {
  CameraIntrinsics k;
  k.fx = 525.5;
  k.fy = 524.25;
  k.cx = 319.5;
  k.cy = 239.75;
  k.width = 640;
  k.height = 480;
  return k;
}

std::string CameraInfoYaml(const std::string& d = "[0, 0, 0, 0, 0]") {
  return "image_width: 640\n"
         "image_height: 480\n"
         "camera_name: depth_camera\n"
         "camera_matrix:\n"
         "  rows: 3\n"
         "  cols: 3\n"
         "  data: [525.5, 0, 319.5, 0, 524.25, 239.75, 0, 0, 1]\n"
         "distortion_model: plumb_bob\n"
         "distortion_coefficients:\n"
         "  rows: 1\n"
         "  cols: 5\n"
         "  data: " + d + "\n"
         "rectification_matrix:\n"
         "  rows: 3\n"
         "  cols: 3\n"
         "  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]\n"
         "projection_matrix:\n"
         "  rows: 3\n"
         "  cols: 4\n"
         "  data: [525.5, 0, 319.5, 0, 0, 524.25, 239.75, 0, 0, 0, 1, 0]\n";
}

TEST(DepthIoIntrinsicsFormsTest, ReadsRosCameraInfoYaml) {
  const std::string dir = testing::TempDir();
  WriteBytes(dir + "/camera_info.yaml", CameraInfoYaml());
  EXPECT_EQ(ReadIntrinsics(dir + "/camera_info.yaml"), FormIntrinsics());
  // Block-style lists and a .yml name read the same.
  std::string block = CameraInfoYaml();
  const std::string flow = "  data: [525.5, 0, 319.5, 0, 524.25, 239.75, 0, 0, 1]\n";
  block.replace(block.find(flow), flow.size(),
                "  data:\n  - 525.5\n  - 0\n  - 319.5\n  - 0\n  - 524.25\n  - 239.75\n  - 0\n"
                "  - 0\n  - 1\n");
  WriteBytes(dir + "/block.yml", block);
  EXPECT_EQ(ReadIntrinsics(dir + "/block.yml"), FormIntrinsics());
}

TEST(DepthIoIntrinsicsFormsTest, ReadsRosCameraInfoJsonAndKMatrixJson) {
  const std::string dir = testing::TempDir();
  // ROS 1 sensor_msgs/CameraInfo as JSON (e.g. rostopic echo -n1 --json).
  WriteBytes(dir + "/info1.json",
             R"({"header": {"frame_id": "depth"}, "height": 480, "width": 640,
                 "distortion_model": "plumb_bob", "D": [0.0, 0.0, 0.0, 0.0, 0.0],
                 "K": [525.5, 0, 319.5, 0, 524.25, 239.75, 0, 0, 1],
                 "R": [1, 0, 0, 0, 1, 0, 0, 0, 1],
                 "P": [525.5, 0, 319.5, 0, 0, 524.25, 239.75, 0, 0, 0, 1, 0],
                 "binning_x": 0, "binning_y": 0})");
  EXPECT_EQ(ReadIntrinsics(dir + "/info1.json"), FormIntrinsics());
  // ROS 2 spells them k, d.
  WriteBytes(dir + "/info2.json",
             R"({"height": 480, "width": 640, "d": [],
                 "k": [525.5, 0, 319.5, 0, 524.25, 239.75, 0, 0, 1]})");
  EXPECT_EQ(ReadIntrinsics(dir + "/info2.json"), FormIntrinsics());
  // A plain 3x3 K.
  WriteBytes(dir + "/k.json",
             R"({"K": [[525.5, 0, 319.5], [0, 524.25, 239.75], [0, 0, 1]],
                 "width": 640, "height": 480, "D": [0, 0, 0, 0]})");
  EXPECT_EQ(ReadIntrinsics(dir + "/k.json"), FormIntrinsics());
}

TEST(DepthIoIntrinsicsFormsTest, RejectsDistortionSkewAndMalformedMatrices) {
  const std::string dir = testing::TempDir();
  const std::string d = dir + "/distorted.yaml";
  WriteBytes(d, CameraInfoYaml("[0.1, -0.2, 0, 0, 0]"));
  ExpectInputError([&] { ReadIntrinsics(d); },
                   {d, "'distortion_coefficients.data' has non-zero distortion coefficients "
                       "[0.1, -0.2, 0, 0, 0] (plumb_bob)",
                    "rectified"});
  struct Case {
    std::string json, fragment;
  };
  const std::vector<Case> cases = {
      {R"({"K": [[500, 0, 10], [0, 500, 10], [0, 0, 1]], "width": 20, "height": 20, "D": [0.01]})",
       "key 'D' has non-zero distortion coefficients [0.01]"},
      {R"({"K": [[500, 2, 10], [0, 500, 10], [0, 0, 1]], "width": 20, "height": 20})",
       "skew K[0][1] = 2"},
      {R"({"K": [[500, 0, 10], [0, 500, 10], [0, 0, 2]], "width": 20, "height": 20})",
       "must have the form [[fx, 0, cx], [0, fy, cy], [0, 0, 1]]"},
      {R"({"K": [500, 0, 10, 0, 500, 10, 0, 0], "width": 20, "height": 20})",
       "'K' must be 3 rows of 3 numbers"},
      {R"({"K": [[500, 0, 10], [0, 500], [0, 0, 1]], "width": 20, "height": 20})",
       "'K[1]' must be a list of 3 numbers"},
      {R"({"K": [[500, 0, 10], [0, 500, 10], [0, 0, 1]], "height": 20})", "missing key 'width'"},
      {R"({"K": [[500, 0, 30], [0, 500, 10], [0, 0, 1]], "width": 20, "height": 20})", "cx = 30"},
  };
  for (std::size_t i = 0; i < cases.size(); ++i) {
    SCOPED_TRACE(cases[i].json);
    const std::string p = dir + "/kbad" + std::to_string(i) + ".json";
    WriteBytes(p, cases[i].json);
    ExpectInputError([&] { ReadIntrinsics(p); }, {p, cases[i].fragment});
  }
  const std::string y = dir + "/bad.yaml";
  WriteBytes(y, "image_width: 640\nimage_height: 480\ncamera_matrix:\n  data: [1, 2\n");
  ExpectInputError([&] { ReadIntrinsics(y); }, {y, "invalid YAML at line "});
  WriteBytes(y, "image_width: 640\nimage_height: 480\n");
  ExpectInputError([&] { ReadIntrinsics(y); }, {y, "missing key 'fx' (or Berkeley '_fx', ROS "
                                                   "camera_info 'camera_matrix', or 'K')"});
  WriteBytes(y, "- 1\n- 2\n");
  ExpectInputError([&] { ReadIntrinsics(y); }, {y, "expected a YAML mapping"});
}

// --------------------------------------------------- the pose JSON schema --

TEST(DepthIoPoseSchemaTest, PositionAndTranslationAreSynonyms) {
  const std::string dir = testing::TempDir();
  const std::string q = R"("quaternion_wxyz": [0.70710678, 0, 0, 0.70710678])";
  WriteBytes(dir + "/pos.json", R"({"position": [1, 2, 3], )" + q + "}");
  WriteBytes(dir + "/tr.json", R"({"translation": [1, 2, 3], )" + q + "}");
  WriteBytes(dir + "/both.json", R"({"translation": [1, 2, 3], "position": [1, 2, 3], )" + q + "}");
  const Pose a = ReadPose(dir + "/pos.json");
  EXPECT_EQ(a.matrix(), ReadPose(dir + "/tr.json").matrix());
  EXPECT_EQ(a.matrix(), ReadPose(dir + "/both.json").matrix());
  EXPECT_TRUE(a.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  const std::string diff = dir + "/differ.json";
  WriteBytes(diff, R"({"translation": [1, 2, 3], "position": [1, 2, 4], )" + q + "}");
  ExpectInputError([&] { ReadPose(diff); },
                   {diff, "keys 'position' and 'translation' are synonyms but differ ([1, 2, 4] "
                          "vs [1, 2, 3])"});
  // A whole plan JSON is not a pose: the message says what to pass instead.
  const std::string plan = dir + "/plan.json";
  WriteBytes(plan, R"({"status": "ok", "viewpoint": {"position": [1, 2, 3], )" + q + "}}");
  ExpectInputError([&] { ReadPose(plan); },
                   {plan, "this looks like a plan JSON", "jq .viewpoint plan.json"});
  // WritePose writes the plan JSON's key.
  WritePose(dir + "/written.json", a);
  EXPECT_TRUE(Contains(ReadBytes(dir + "/written.json"), "\"position\": [1, 2, 3]"));
}

// The table of a straight-down camera seen in C: z_T = -z_C.
Pose StraightDownTable_CT() {
  Pose X_CT = Pose::Identity();
  X_CT.linear() = Eigen::Vector3d(1, -1, -1).asDiagonal();
  X_CT.translation() = Eigen::Vector3d(0, 0, 0.65);
  return X_CT;
}

TEST(DepthIoPoseSchemaTest, RosOrderQuaternionIsCaughtByTheTable) {
  const std::string dir = testing::TempDir();
  const Pose X_CT = StraightDownTable_CT();
  // Straight down at 0.65 m: R_WC = Rot(x, pi), [w, x, y, z] = [0, 1, 0, 0].
  const std::string good = dir + "/down.json";
  WriteBytes(good, R"({"position": [0, 0, 0.65], "quaternion_wxyz": [0, 1, 0, 0]})");
  EXPECT_EQ(CheckCameraPoseAgainstTable(ReadPose(good), X_CT, good), "");
  // The same rotation in ROS order [x, y, z, w] = [1, 0, 0, 0] reads as the
  // identity: the camera looks up and the table (1.3 m up) faces down.
  const std::string ros = dir + "/ros_order.json";
  WriteBytes(ros, R"({"position": [0, 0, 0.65], "quaternion_wxyz": [1, 0, 0, 0]})");
  const Pose X_WC = ReadPose(ros);
  EXPECT_NEAR((X_WC * X_CT).translation().z(), 1.3, 1e-12);
  ExpectInputError([&] { CheckCameraPoseAgainstTable(X_WC, X_CT, ros); },
                   {ros, "the table faces down in the world frame",
                    "quaternion_wxyz looks like x,y,z,w (ROS order): write [w, x, y, z] = "
                    "[0, 1, 0, 0]"});
  // Facing down without that explanation (a matrix, or numbers whose x,y,z,w
  // reading faces down too): a warning, not an error.
  const std::string m = dir + "/up.json";
  WriteBytes(m, R"({"matrix": [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0.65], [0, 0, 0, 1]]})");
  const std::string warning = CheckCameraPoseAgainstTable(ReadPose(m), X_CT, m);
  EXPECT_TRUE(Contains(warning, m + ": warning: the table faces down in the world frame"));
  const std::string z180 = dir + "/z180.json";  // [w,x,y,z] = [0,0,0,1]: camera looks up
  WriteBytes(z180, R"({"position": [0, 0, 0.65], "quaternion_wxyz": [0, 0, 0, 1]})");
  EXPECT_TRUE(Contains(CheckCameraPoseAgainstTable(ReadPose(z180), X_CT, z180), "warning"));
  // A tilted but upward table passes.
  const Pose tilted = MakePose(Eigen::Vector3d(0, 0, 0.65),
                               Eigen::Quaterniond(Eigen::AngleAxisd(M_PI - 0.6, Eigen::Vector3d::UnitX())));
  WritePose(dir + "/tilted.json", tilted);
  EXPECT_EQ(CheckCameraPoseAgainstTable(tilted, X_CT, dir + "/tilted.json"), "");
  // A pose given as numbers (an LCM frame's X_WC): the same rule, the
  // message names the source and the key.
  ExpectInputError(
      [&] {
        CheckCameraPoseAgainstTable(X_WC, X_CT, Eigen::Vector4d(1, 0, 0, 0), "frame of 'r1'",
                                    "X_WC.quaternion_wxyz");
      },
      {"frame of 'r1'", "X_WC.quaternion_wxyz looks like x,y,z,w (ROS order)"});
  EXPECT_TRUE(Contains(
      CheckCameraPoseAgainstTable(X_WC, X_CT, std::nullopt, "frame of 'r1'", "X_WC.quaternion_wxyz"),
      "frame of 'r1': warning: the table faces down"));
  EXPECT_EQ(CheckCameraPoseAgainstTable(ReadPose(good), X_CT, Eigen::Vector4d(0, 1, 0, 0), "frame",
                                        "X_WC.quaternion_wxyz"),
            "");
  // Written [1, 0, 0, 0] (the identity, and the ROS order of a straight-down
  // camera): the hint also says what an identity X_WC would mean.
  ExpectInputError(
      [&] {
        CheckCameraPoseAgainstTable(X_WC, X_CT, Eigen::Vector4d(1, 0, 0, 0), "frame",
                                    "X_WC.quaternion_wxyz");
      },
      {"write [w, x, y, z] = [0, 1, 0, 0]", "if the identity was meant (W = the camera frame)"});
}

TEST(DepthIoPoseSchemaTest, ANumberOutOfRangeIsAnInputErrorNamingTheFile) {
  const std::string path = testing::TempDir() + "/overflow.json";
  WriteBytes(path, R"({"position": [0, 0, 1e400], "quaternion_wxyz": [1, 0, 0, 0]})");
  ExpectInputError([&] { ReadPose(path); }, {path, "invalid JSON", "number overflow"});
}

// A real frame's .intr, converted to ROS camera_info YAML and to a K-matrix
// JSON, gives the same intrinsics (exactly).
TEST(DepthIoRealDataTest, PrimesenseIntrAsCameraInfoIsIdentical) {
  GADS_REQUIRE_REAL_DATA(root);
  const CameraIntrinsics k = ReadIntrinsics(root + "/clutter-primesense/primesense.intr");
  std::ostringstream yaml;
  yaml.precision(17);
  yaml << "image_width: " << k.width << "\nimage_height: " << k.height
       << "\ncamera_name: primesense\ncamera_matrix:\n  rows: 3\n  cols: 3\n  data: [" << k.fx
       << ", 0, " << k.cx << ", 0, " << k.fy << ", " << k.cy << ", 0, 0, 1]\n"
       << "distortion_model: plumb_bob\ndistortion_coefficients:\n  rows: 1\n  cols: 5\n"
       << "  data: [0, 0, 0, 0, 0]\n";
  const std::string dir = testing::TempDir();
  WriteBytes(dir + "/primesense_info.yaml", yaml.str());
  EXPECT_EQ(ReadIntrinsics(dir + "/primesense_info.yaml"), k);
  std::ostringstream json;
  json.precision(17);
  json << R"({"K": [[)" << k.fx << ", 0, " << k.cx << "], [0, " << k.fy << ", " << k.cy
       << R"(], [0, 0, 1]], "width": )" << k.width << R"(, "height": )" << k.height << "}";
  WriteBytes(dir + "/primesense_k.json", json.str());
  EXPECT_EQ(ReadIntrinsics(dir + "/primesense_k.json"), k);
}

// --------------------------------------------------------- DepthImage --

// ParseIntrinsics / ParsePose: the in-memory halves of the file readers
// (tests/fuzz feeds them): the same result, errors naming `name`, and the
// name's extension picking the pose format.
TEST(DepthIoParseTest, InMemoryReadersMatchTheFileReaders) {
  const std::string dir = testing::TempDir();
  const std::string intr = R"({"_fx": 525, "_fy": 526, "_cx": 319.5, "_cy": 239.5, )"
                           R"("_width": 640, "_height": 480})";
  WriteBytes(dir + "/k.intr", intr);
  EXPECT_TRUE(ParseIntrinsics(intr, "mem.intr") == ReadIntrinsics(dir + "/k.intr"));
  ExpectInputError([] { ParseIntrinsics("{\"fx\": 1}", "mem.json"); },
                   {"mem.json", "missing key 'fy'"});

  const std::string tq =
      R"({"translation": [1, 2, 3], "quaternion_wxyz": [0.70710678, 0, 0, 0.70710678]})";
  WriteBytes(dir + "/tq.json", tq);
  EXPECT_EQ(ParsePose(tq, "mem.json").matrix(), ReadPose(dir + "/tq.json").matrix());
  const std::string tf = "cam\nworld\n1 2 3\n0 -1 0\n1 0 0\n0 0 1\n";
  WriteBytes(dir + "/x.tf", tf);
  EXPECT_EQ(ParsePose(tf, "mem.TF").matrix(), ReadPose(dir + "/x.tf").matrix());
  // The extension decides: .tf text is not JSON, JSON is not .tf text.
  ExpectInputError([&] { ParsePose(tf, "mem.json"); }, {"mem.json", "JSON"});
  ExpectInputError([&] { ParsePose(tq, "mem.tf"); }, {"mem.tf", "6 non-empty lines"});
}

TEST(DepthIoDepthImageTest, ReadsMatchingPairAndRejectsSizeMismatch) {
  const std::string dir = testing::TempDir();
  CameraIntrinsics k;
  k.fx = k.fy = 100;
  k.cx = 5.5;
  k.cy = 3.5;
  k.width = 12;
  k.height = 8;
  WriteIntrinsics(dir + "/k.json", k);
  WriteDepthMap(dir + "/d.npy", GradientDepth(8, 12));
  const DepthImage image = ReadDepthImage(dir + "/d.npy", dir + "/k.json", {});
  EXPECT_EQ(image.intrinsics, k);
  EXPECT_EQ(MaxAbsDiff(image.depth, GradientDepth(8, 12)), 0.0);

  WriteDepthMap(dir + "/t.npy", GradientDepth(12, 8));  // transposed size
  ExpectInputError([&] { ReadDepthImage(dir + "/t.npy", dir + "/k.json", {}); },
                   {"t.npy", "8x12 does not match intrinsics width x height 12x8"});
  WriteDepthMap(dir + "/small.png", GradientDepth(4, 6));
  ExpectInputError([&] { ReadDepthImage(dir + "/small.png", dir + "/k.json", {}); },
                   {"small.png", "6x4 does not match"});
}

// ------------------------------------------------------------ real data --

TEST(DepthIoRealDataTest, PrimesenseDepthIntrinsicsAndPose) {
  GADS_REQUIRE_REAL_DATA(root);
  for (const std::string scene : {"clutter-primesense", "single_object-primesense"}) {
    SCOPED_TRACE(scene);
    const std::string dir = root + "/" + scene;
    const CameraIntrinsics k = ReadIntrinsics(dir + "/primesense.intr");
    EXPECT_EQ(k.fx, 525.0);
    EXPECT_EQ(k.fy, 525.0);
    EXPECT_EQ(k.cx, 319.5);
    EXPECT_EQ(k.cy, 239.5);
    EXPECT_EQ(k.width, 640);
    EXPECT_EQ(k.height, 480);

    const DepthImage image =
        ReadDepthImage(dir + "/depth_0.npy", dir + "/primesense.intr", {});
    ASSERT_EQ(image.depth.rows, 480);
    ASSERT_EQ(image.depth.cols, 640);
    ASSERT_EQ(image.depth.type(), CV_32FC1);
    std::vector<float> valid;
    for (int r = 0; r < 480; ++r) {
      for (int c = 0; c < 640; ++c) {
        const float z = image.depth.at<float>(r, c);
        if (z > 0) valid.push_back(z);
      }
    }
    EXPECT_GT(valid.size(), 0.5 * 480 * 640);
    std::sort(valid.begin(), valid.end());
    const float p01 = valid[valid.size() / 100];
    const float median = valid[valid.size() / 2];
    const float p99 = valid[valid.size() * 99 / 100];
    EXPECT_GT(p01, 0.4f);
    EXPECT_LT(p99, 1.2f);
    EXPECT_GT(median, 0.5f);
    EXPECT_LT(median, 1.0f);

    // X_WC: camera ~0.87 m above the world origin, looking roughly down.
    const Pose X_WC = ReadPose(dir + "/primesense.tf");
    EXPECT_TRUE(IsRigid(X_WC));
    EXPECT_GT(X_WC.translation().z(), 0.5);
    EXPECT_LT(X_WC.translation().z(), 1.2);
    const Eigen::Vector3d z_C_in_W = X_WC.linear().col(2);
    EXPECT_LT(z_C_in_W.z(), -0.95);  // optical axis within ~18 deg of straight down
    // Checks the reading of the file's rotation rows as R_WC: the table
    // (most pixels) must then lie on one horizontal plane z_W = const, about
    // 0.6-0.8 m below the camera. Read as R_CW instead, the 12-degree tilt
    // smears the table over ~20 cm of height.
    const auto heights = [&](const Pose& X) {
      std::vector<double> z_W;
      for (int r = 0; r < 480; r += 4) {
        for (int c = 0; c < 640; c += 4) {
          const float z = image.depth.at<float>(r, c);
          if (z > 0) z_W.push_back((X * k.Backproject(c, r, z)).z());
        }
      }
      std::sort(z_W.begin(), z_W.end());
      return z_W;
    };
    const std::vector<double> z_W = heights(X_WC);
    const double table_z = z_W[z_W.size() / 2];
    const double spread = z_W[z_W.size() * 6 / 10] - z_W[z_W.size() / 10];
    EXPECT_LT(spread, 0.01);
    const double camera_height = X_WC.translation().z() - table_z;
    EXPECT_GT(camera_height, 0.6);
    EXPECT_LT(camera_height, 0.8);
    RecordProperty(scene + "_table_z_W_m", std::to_string(table_z));
    RecordProperty(scene + "_camera_height_above_table_m", std::to_string(camera_height));
    Pose transposed = X_WC;
    transposed.linear() = X_WC.linear().transpose();
    const std::vector<double> z_W_wrong = heights(transposed);
    EXPECT_GT(z_W_wrong[z_W_wrong.size() * 6 / 10] - z_W_wrong[z_W_wrong.size() / 10], 0.05);
  }
}

TEST(DepthIoRealDataTest, AllPrimesenseFramesLoadAndRoundTrip) {
  GADS_REQUIRE_REAL_DATA(root);
  const std::string out = testing::TempDir() + "/copy.npy";
  int frames = 0;
  for (const auto& [scene, count] : std::vector<std::pair<std::string, int>>{
           {"clutter-primesense", 5}, {"single_object-primesense", 10}}) {
    for (int i = 0; i < count; ++i) {
      const std::string path = root + "/" + scene + "/depth_" + std::to_string(i) + ".npy";
      SCOPED_TRACE(path);
      const cv::Mat d = ReadDepthMap(path, {});
      ASSERT_EQ(d.size(), cv::Size(640, 480));
      EXPECT_GT(cv::countNonZero(d), 480 * 640 / 2);
      WriteDepthMap(out, d);
      EXPECT_EQ(MaxAbsDiff(ReadDepthMap(out, {}), d), 0.0);
      ++frames;
    }
  }
  EXPECT_EQ(frames, 15);
}

}  // namespace
}  // namespace gads
