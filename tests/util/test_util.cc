#include "test_util.h"

#include <sys/wait.h>

#include <array>
#include <cstdio>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "gads/core/check.h"

namespace gads::testing {

std::optional<std::string> RealDepthDir() {
  namespace fs = std::filesystem;
  std::vector<fs::path> candidates;
  if (const char* env = std::getenv("GADS_SHARED_DATA")) {
    candidates.push_back(fs::path(env) / "real-depth");
  }
  candidates.push_back(fs::path(GADS_SOURCE_DIR) / ".." / "shared" / "data" / "real-depth");
  for (const auto& p : candidates) {
    std::error_code ec;
    if (fs::is_directory(p, ec)) return fs::canonical(p).string();
  }
  return std::nullopt;
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::string ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "expected an InputError";
  return "";
}

std::string TempDir() {
  namespace fs = std::filesystem;
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = "gads_test";
  if (info) name += std::string("_") + info->test_suite_name() + "_" + info->name();
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  const fs::path dir = fs::temp_directory_path() / name;
  fs::create_directories(dir);
  return dir.string();
}

SyntheticFrame RenderFrame(const SyntheticScene& scene, const Pose& X_WC,
                           const CameraIntrinsics& intrinsics) {
  SyntheticRender render = RenderSyntheticScene(scene, intrinsics, X_WC);
  SyntheticFrame frame;
  frame.image.depth = render.depth;
  frame.image.intrinsics = intrinsics;
  frame.X_WC = X_WC;
  frame.object_id = render.object_id;
  return frame;
}

SyntheticObject MakeBox(const Eigen::Vector3d& size, double x, double y, double yaw) {
  SyntheticObject o;
  o.shape = SyntheticObject::Shape::kBox;
  o.size = size;
  o.X_WO = Pose::Identity();
  o.X_WO.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  o.X_WO.translation() = Eigen::Vector3d(x, y, size.z() / 2);
  return o;
}

SyntheticObject MakeUprightCylinder(double diameter, double height, double x, double y) {
  SyntheticObject o;
  o.shape = SyntheticObject::Shape::kCylinder;
  o.size = {diameter, diameter, height};
  o.X_WO = Pose::Identity();
  o.X_WO.translation() = Eigen::Vector3d(x, y, height / 2);
  return o;
}

SyntheticObject MakeLyingCylinder(double diameter, double length, double x, double y,
                                  double yaw) {
  SyntheticObject o;
  o.shape = SyntheticObject::Shape::kCylinder;
  o.size = {diameter, diameter, length};
  o.X_WO = Pose::Identity();
  // Cylinder axis z_O along the horizontal direction yaw.
  o.X_WO.linear() = (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
  o.X_WO.translation() = Eigen::Vector3d(x, y, diameter / 2);
  return o;
}

SyntheticObject MakeSphere(double diameter, double x, double y) {
  SyntheticObject o;
  o.shape = SyntheticObject::Shape::kSphere;
  o.size = {diameter, diameter, diameter};
  o.X_WO = Pose::Identity();
  o.X_WO.translation() = Eigen::Vector3d(x, y, diameter / 2);
  return o;
}

bool PointInside(const SyntheticObject& object, const Eigen::Vector3d& p_W, double margin) {
  const Eigen::Vector3d p = object.X_WO.inverse() * p_W;
  switch (object.shape) {
    case SyntheticObject::Shape::kBox:
      return (p.cwiseAbs() - object.size / 2).maxCoeff() <= margin;
    case SyntheticObject::Shape::kSphere:
      return p.norm() <= object.size.x() / 2 + margin;
    case SyntheticObject::Shape::kCylinder:
      return std::hypot(p.x(), p.y()) <= object.size.x() / 2 + margin &&
             std::abs(p.z()) <= object.size.z() / 2 + margin;
  }
  return false;
}

namespace {
// Calls fn(p_W) on a grid of points filling the box [lo, hi] given in G.
template <typename Fn>
bool AnyPointInBox(const Pose& X_WG, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, Fn fn) {
  constexpr int kSteps = 6;
  for (int i = 0; i <= kSteps; ++i) {
    for (int j = 0; j <= kSteps; ++j) {
      for (int k = 0; k <= kSteps; ++k) {
        const Eigen::Vector3d t(double(i) / kSteps, double(j) / kSteps, double(k) / kSteps);
        const Eigen::Vector3d p_G = lo + (hi - lo).cwiseProduct(t);
        if (fn(X_WG * p_G)) return true;
      }
    }
  }
  return false;
}
}  // namespace

int GripperCollision(const SyntheticScene& scene, const Pose& X_WG, double opening,
                     double tolerance, std::string* which) {
  const GripperConfig g;
  const double half = opening / 2;
  const double y = g.finger_width / 2;
  // Shrink the solids by the tolerance instead of growing the objects.
  const Eigen::Vector3d shrink = Eigen::Vector3d::Constant(tolerance);
  struct Solid {
    Eigen::Vector3d lo, hi;
  };
  const Solid solids[] = {
      {{-half - g.finger_thickness, -y, -g.finger_length}, {-half, y, 0}},
      {{half, -y, -g.finger_length}, {half + g.finger_thickness, y, 0}},
      {{-g.palm_width / 2, -g.palm_depth / 2, -g.finger_length - g.palm_height},
       {g.palm_width / 2, g.palm_depth / 2, -g.finger_length}},
  };
  const char* names[] = {"left finger", "right finger", "palm"};
  for (int part = 0; part < 3; ++part) {
    const Solid& s = solids[part];
    if (which) *which = names[part];
    const Eigen::Vector3d lo = s.lo + shrink, hi = s.hi - shrink;
    if (AnyPointInBox(X_WG, lo, hi, [&](const Eigen::Vector3d& p) { return p.z() < -tolerance; })) {
      return -1;
    }
    for (size_t i = 0; i < scene.objects.size(); ++i) {
      if (AnyPointInBox(X_WG, lo, hi,
                        [&](const Eigen::Vector3d& p) { return PointInside(scene.objects[i], p); })) {
        return static_cast<int>(i);
      }
    }
  }
  return -2;
}

int ObjectBetweenJaws(const SyntheticScene& scene, const Pose& X_WG, double opening) {
  const GripperConfig g;
  const Eigen::Vector3d lo(-opening / 2, -g.finger_width / 2, -g.finger_length);
  const Eigen::Vector3d hi(opening / 2, g.finger_width / 2, 0);
  for (size_t i = 0; i < scene.objects.size(); ++i) {
    if (AnyPointInBox(X_WG, lo, hi,
                      [&](const Eigen::Vector3d& p) { return PointInside(scene.objects[i], p); })) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

CommandRun RunCommand(const std::string& command) {
  CommandRun r;
  FILE* pipe = popen((command + " 2>&1").c_str(), "r");
  if (!pipe) return r;
  std::array<char, 4096> buffer;
  size_t n = 0;
  while ((n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0) r.out.append(buffer.data(), n);
  const int status = pclose(pipe);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return r;
}

}  // namespace gads::testing
