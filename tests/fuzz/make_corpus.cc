// Writes the seed corpora of tests/fuzz/corpus/ (README.md, "Seed corpora")
// with the production writers, so that every seed is an input GADS itself
// produces or accepts, and the YAML dictionary dict/yaml_config.dict:
//
//   fuzz_make_corpus FUZZ_DIR [REAL_DEPTH_DIR]     (FUZZ_DIR: tests/fuzz)
//
// REAL_DEPTH_DIR (../shared/data/real-depth/clutter-primesense) gives a
// 16 x 12 subsampled crop of a real PrimeSense frame, written in every depth
// format and as LCM frames; without it a synthetic map is used. The
// committed seeds that are copies (deploy/*.yaml, primesense.intr/.tf) are
// not written here. Deterministic: the same libraries write the same bytes.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>
#include <string>
#include <vector>

#include <opencv2/core.hpp>

#include "gads/core/camera.h"
#include "gads/core/check.h"
#include "gads/core/depth_io.h"
#include "gads/core/pose.h"
#include "gads/daemon/daemon_config.h"
#include "gads/lcm_client/lcm_convert.h"
#include "gads/sim/sim_yaml.h"
#include "gads/yaml/config_yaml.h"

namespace fs = std::filesystem;
using namespace gads;

namespace {

void WriteFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
  out.close();
  GADS_THROW_UNLESS(!out.fail(), path.string() << ": write error");
  std::printf("%s (%zu bytes)\n", path.c_str(), bytes.size());
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::string s((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  return s;
}

// A .npy file with a hand-written header (WriteDepthMap writes only <f4 v1.0).
std::string Npy(int major, const std::string& dict, const std::string& data) {
  std::string header = dict;
  const std::size_t prefix = major == 1 ? 10 : 12;
  header.append((64 - (prefix + header.size() + 1) % 64) % 64, ' ');
  header.push_back('\n');
  std::string out = "\x93NUMPY";
  out.push_back(static_cast<char>(major));
  out.push_back('\0');
  const std::size_t n = header.size();
  for (std::size_t b = 0; b < (major == 1 ? 2u : 4u); ++b) {
    out.push_back(static_cast<char>((n >> (8 * b)) & 0xff));
  }
  return out + header + data;
}

template <typename T>
std::string LittleEndian(const std::vector<T>& values) {
  std::string s(values.size() * sizeof(T), '\0');
  std::memcpy(s.data(), values.data(), s.size());  // the generator host is little-endian
  return s;
}

// 16 x 12 depth in metres: a real crop when `real` has depth_0.npy, else a
// synthetic table with a box; a few missing pixels either way.
cv::Mat SeedDepth(const fs::path& real) {
  cv::Mat depth(12, 16, CV_32FC1);
  if (!real.empty() && fs::exists(real / "depth_0.npy")) {
    const cv::Mat full = ReadDepthMap((real / "depth_0.npy").string(), DepthReadOptions{});
    for (int r = 0; r < depth.rows; ++r) {
      for (int c = 0; c < depth.cols; ++c) {
        depth.at<float>(r, c) = full.at<float>(360 + 10 * r, 120 + 10 * c);
      }
    }
  } else {
    for (int r = 0; r < depth.rows; ++r) {
      for (int c = 0; c < depth.cols; ++c) {
        const bool box = r >= 4 && r < 9 && c >= 5 && c < 11;
        depth.at<float>(r, c) = box ? 0.62f : 0.70f + 0.004f * r;
      }
    }
  }
  depth.at<float>(0, 0) = 0.0f;
  depth.at<float>(11, 15) = 0.0f;
  return depth;
}

CameraIntrinsics SeedIntrinsics(const fs::path& real) {
  CameraIntrinsics k{525.0, 525.0, 319.5, 239.5, 640, 480};
  if (!real.empty() && fs::exists(real / "primesense.intr")) {
    k = ReadIntrinsics((real / "primesense.intr").string());
  }
  return k.Scaled(16, 12);
}

std::string Encode(depth_frame_t frame) {
  frame.utime = 1700000000000000;  // fixed: deterministic seeds
  std::string bytes(static_cast<std::size_t>(frame.getEncodedSize()), '\0');
  GADS_THROW_UNLESS(frame.encode(bytes.data(), 0, static_cast<int>(bytes.size())) ==
                        static_cast<int>(bytes.size()),
                    "encoding a seed frame");
  return bytes;
}

// The YAML configs: one small seed per section of the full schema, every key
// at its default, under the top-level key all three loaders read (planner:,
// daemon:, sim:); small seeds fuzz much faster than one whole dump.
void WriteConfigSections(const fs::path& dir, const std::string& top, const YAML::Node& section) {
  YAML::Node scalars(YAML::NodeType::Map);
  for (const auto& item : section) {
    const std::string key = item.first.as<std::string>();
    if (item.second.IsMap()) {
      YAML::Node seed(YAML::NodeType::Map);
      seed[top][key] = item.second;
      WriteFile(dir / (top + "_" + key + ".yaml"), yaml::Dump(seed));
    } else {
      scalars[key] = item.second;
    }
  }
  if (scalars.size() > 0) {
    YAML::Node seed(YAML::NodeType::Map);
    seed[top] = scalars;
    WriteFile(dir / (top + "_scalars.yaml"), yaml::Dump(seed));
  }
}

// Every key and every non-numeric value of `node`, as dictionary words.
void CollectWords(const YAML::Node& node, std::set<std::string>* words) {
  if (node.IsMap()) {
    for (const auto& item : node) {
      words->insert(item.first.as<std::string>() + ":");
      CollectWords(item.second, words);
    }
  } else if (node.IsSequence()) {
    for (const auto& item : node) CollectWords(item, words);
  } else if (node.IsScalar()) {
    double number;
    if (!YAML::convert<double>::decode(node, number)) words->insert(node.Scalar());
  }
}

// A libFuzzer dictionary (-dict=): one quoted word a line.
void WriteDictionary(const fs::path& path, const std::set<std::string>& words) {
  std::string text = "# Generated by tests/fuzz/make_corpus.cc: config keys, names, YAML syntax.\n";
  for (const std::string& w : words) {
    if (w.empty()) continue;  // libFuzzer rejects an empty entry ("")
    std::string quoted;
    for (char c : w) {
      if (c == '"' || c == '\\') quoted += '\\';
      quoted += c;
    }
    text += "\"" + quoted + "\"\n";
  }
  WriteFile(path, text);
}

int Main(int argc, char** argv) {
  GADS_THROW_UNLESS(argc == 2 || argc == 3, "usage: fuzz_make_corpus FUZZ_DIR [REAL_DEPTH_DIR]");
  const fs::path fuzz_dir(argv[1]);
  const fs::path out = fuzz_dir / "corpus";
  const fs::path real(argc == 3 ? argv[2] : "");
  for (const char* t : {"depth_npy", "depth_png", "depth_tiff", "depth_exr", "intrinsics",
                        "pose_json", "pose_tf", "lcm_frame", "yaml_config"}) {
    fs::create_directories(out / t);
  }
  const cv::Mat depth = SeedDepth(real);
  const CameraIntrinsics k = SeedIntrinsics(real);
  const fs::path tmp = fs::temp_directory_path() / ("gads-make-corpus-" + std::to_string(getpid()));
  fs::create_directories(tmp);

  // Depth files, through WriteDepthMap.
  for (const char* ext : {".npy", ".png", ".tif", ".exr"}) {
    const fs::path file = tmp / (std::string("crop") + ext);
    WriteDepthMap(file.string(), depth);
    const std::string dir = std::string(ext) == ".npy"   ? "depth_npy"
                            : std::string(ext) == ".png" ? "depth_png"
                            : std::string(ext) == ".tif" ? "depth_tiff"
                                                         : "depth_exr";
    WriteFile(out / dir / (std::string("crop") + ext), ReadFile(file));
  }
  // .npy variants WriteDepthMap does not write: uint16, float64, (H, W, 1),
  // header versions 2.0 and 3.0, double quotes.
  std::vector<std::uint16_t> u16;
  std::vector<double> f64;
  for (int i = 0; i < 12; ++i) {
    u16.push_back(static_cast<std::uint16_t>(600 + 7 * i));
    f64.push_back(i == 3 ? std::numeric_limits<double>::quiet_NaN() : 0.6 + 0.01 * i);
  }
  WriteFile(out / "depth_npy" / "u2_3x4.npy",
            Npy(1, "{'descr': '<u2', 'fortran_order': False, 'shape': (3, 4), }",
                LittleEndian(u16)));
  WriteFile(out / "depth_npy" / "f8_4x3x1_v2.npy",
            Npy(2, "{'descr': '<f8', 'fortran_order': False, 'shape': (4, 3, 1), }",
                LittleEndian(f64)));
  WriteFile(out / "depth_npy" / "f4_2x6_v3_dquote.npy",
            Npy(3, "{\"shape\": (2L, 6L), \"fortran_order\": False, \"descr\": \"<f4\"}",
                LittleEndian(std::vector<float>(12, 0.75f))));

  // Intrinsics (plain JSON; the Berkeley .intr seed is a copy).
  WriteIntrinsics((tmp / "k.json").string(), k);
  WriteFile(out / "intrinsics" / "crop.json", ReadFile(tmp / "k.json"));

  // Poses: translation + quaternion (WritePose), the matrix form, a .tf
  // from the world to the camera (the reader inverts it).
  const Pose X_WC = MakePose(Eigen::Vector3d(0.21, 0.004, 0.87),
                             Eigen::Quaterniond(Eigen::AngleAxisd(2.9, Eigen::Vector3d(0.1, 1, 0.2).normalized())));
  WritePose((tmp / "X_WC.json").string(), X_WC);
  WriteFile(out / "pose_json" / "tq.json", ReadFile(tmp / "X_WC.json"));
  {
    char buf[512];
    const Eigen::Matrix4d M = X_WC.matrix();
    std::string text = "{\"matrix\": [";
    for (int r = 0; r < 4; ++r) {
      std::snprintf(buf, sizeof buf, "%s[%.9g, %.9g, %.9g, %.9g]", r ? ", " : "", M(r, 0),
                    M(r, 1), M(r, 2), M(r, 3));
      text += buf;
    }
    WriteFile(out / "pose_json" / "matrix.json", text + "]}\n");
    const Pose X_CW = X_WC.inverse(Eigen::Isometry);
    std::snprintf(buf, sizeof buf,
                  "world\ncamera\n%.6f %.6f %.6f\n%.6f %.6f %.6f\n%.6f %.6f %.6f\n%.6f %.6f %.6f\n",
                  X_CW.translation().x(), X_CW.translation().y(), X_CW.translation().z(),
                  X_CW.linear()(0, 0), X_CW.linear()(0, 1), X_CW.linear()(0, 2),
                  X_CW.linear()(1, 0), X_CW.linear()(1, 1), X_CW.linear()(1, 2),
                  X_CW.linear()(2, 0), X_CW.linear()(2, 1), X_CW.linear()(2, 2));
    WriteFile(out / "pose_tf" / "world_to_camera.tf", buf);
  }

  // LCM frames, through MakeDepthFrame: uint16 little-endian, float32
  // big-endian + zlib with a pose and every override, a second sight.
  DepthImage image{depth, k};
  FrameEncoding plain;
  WriteFile(out / "lcm_frame" / "u16_le.lcm", Encode(MakeDepthFrame(image, nullptr, plain, 1, "arm1")));
  FrameEncoding packed;
  packed.encoding = depth_frame_t::ENCODING_FLOAT32;
  packed.zlib = true;
  packed.big_endian = true;
  depth_frame_t f = MakeDepthFrame(image, &X_WC, packed, 2, "arm_2.left-0");
  f.camera = "primesense overhead";
  f.method = "gads";
  f.k = 10;
  f.seed_set = true;
  f.seed = SeedToLcm(42);
  WriteFile(out / "lcm_frame" / "f32_be_zlib_pose_overrides.lcm", Encode(f));
  FrameEncoding zlib16;
  zlib16.zlib = true;
  WriteFile(out / "lcm_frame" / "u16_zlib_second_sight.lcm",
            Encode(MakeDepthFrame(image, &X_WC, zlib16, 2, "arm1", depth_frame_t::STAGE_SECOND_SIGHT)));

  // Configs, by section (the deploy/*.yaml seeds are copies), and the
  // dictionary: every key and name of the schema, the other enum names,
  // YAML syntax.
  const GadsdConfig gadsd_defaults;
  const YAML::Node gadsd = YAML::Load(yaml::DumpGadsdConfig(gadsd_defaults));
  const YAML::Node sim = YAML::Load(sim::DumpSimConfig(sim::SimFileConfig{}));
  WriteConfigSections(out / "yaml_config", "planner", gadsd["planner"]);
  WriteConfigSections(out / "yaml_config", "daemon", gadsd["daemon"]);
  WriteConfigSections(out / "yaml_config", "sim", sim["sim"]);
  std::set<std::string> words;
  CollectWords(gadsd, &words);
  CollectWords(sim, &words);
  for (const fs::path& file : fs::directory_iterator(out / "yaml_config")) {
    CollectWords(YAML::LoadFile(file.string()), &words);
  }
  for (Method m : AllMethods()) words.insert(ToString(m));
  for (DirectionScore d : {DirectionScore::kEntries, DirectionScore::kCentres}) {
    words.insert(ToString(d));
  }
  for (UnknownSpace u : {UnknownSpace::kFree, UnknownSpace::kOccupied}) words.insert(ToString(u));
  for (const char* syntax : {"---", "...", "- ", ": ", "? ", "[", "]", "{", "}", ", ", "&a ", "*a",
                             "<<: ", "!!str ", "!!int ", "!!float ", "!!map", "!!seq", "|", ">",
                             "~", "null", "true", "false", ".inf", "-.inf", ".nan", "0x", "0o",
                             "1e308", "-1", "4294967296", "9223372036854775808"}) {
    words.insert(syntax);
  }
  fs::create_directories(fuzz_dir / "dict");
  WriteDictionary(fuzz_dir / "dict" / "yaml_config.dict", words);

  fs::remove_all(tmp);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  return RunWithExitCodes("fuzz_make_corpus", [&] { return Main(argc, argv); });
}
