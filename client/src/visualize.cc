#include "visualize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <utility>

#include <opencv2/imgproc.hpp>

#include "gads/core/colormap.h"

namespace gads::cli {
namespace {

const cv::Scalar kGreen(60, 220, 60), kWhite(255, 255, 255), kRed(40, 40, 230),
    kYellow(0, 220, 255);

void Label(cv::Mat* image, const std::string& text, int row = 0) {
  const cv::Point at(8, 20 + 20 * row);
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(0, 0, 0), 3, cv::LINE_AA);
  cv::putText(*image, text, at, cv::FONT_HERSHEY_SIMPLEX, 0.5, kWhite, 1, cv::LINE_AA);
}

bool ProjectPoint(const CameraIntrinsics& k, const Eigen::Vector3d& p_C, cv::Point2f* px) {
  if (p_C.z() < 1e-3) return false;
  const Eigen::Vector2d uv = k.Project(p_C);
  *px = cv::Point2f(static_cast<float>(uv.x()), static_cast<float>(uv.y()));
  return true;
}

cv::Mat ResizeToHeight(const cv::Mat& image, int height) {
  cv::Mat out;
  const double s = static_cast<double>(height) / image.rows;
  cv::resize(image, out, cv::Size(static_cast<int>(std::lround(image.cols * s)), height), 0, 0,
             cv::INTER_NEAREST);
  return out;
}

cv::Scalar QualityColor(double q) {
  cv::Mat1b v(1, 1, static_cast<uchar>(std::clamp(q, 0.0, 1.0) * 255));
  cv::Mat c;
  cv::applyColorMap(v, c, cv::COLORMAP_JET);
  const cv::Vec3b b = c.at<cv::Vec3b>(0, 0);
  return cv::Scalar(b[0], b[1], b[2]);
}

// One direction on a polar plot: its colour value and whether it is ringed.
struct PolarPoint {
  ApproachDirection direction;
  double value = 0.0;   ///< coloured over the plot's [lo, hi] (blue .. red)
  bool ringed = false;  ///< drawn with a white ring (CEM iterations)
};

// The range of the points' values (lo = hi = 0 without points).
std::pair<double, double> ValueRange(const std::vector<double>& values) {
  if (values.empty()) return {0.0, 0.0};
  const auto [lo, hi] = std::minmax_element(values.begin(), values.end());
  return {*lo, *hi};
}

// "colour: NAME lo (blue) .. hi (red)", or one value when all are equal.
std::string ColourLine(const char* name, const std::vector<double>& values, const char* format) {
  const auto [lo, hi] = ValueRange(values);
  char a[32], b[32], text[128];
  std::snprintf(a, sizeof(a), format, lo);
  std::snprintf(b, sizeof(b), format, hi);
  if (std::string(a) == b) {
    std::snprintf(text, sizeof(text), "colour: %s %s (all equal)", name, a);
  } else {
    std::snprintf(text, sizeof(text), "colour: %s %s (blue) .. %s (red)", name, a, b);
  }
  return text;
}

// Polar plot: radius = phi / phi_max, angle = theta (x_T to the right, y_T
// up), the legend lines top left.
cv::Mat PolarPlot(const std::vector<PolarPoint>& points, const ApproachDirection* best, double phi_max,
                  int size, const std::vector<std::string>& legend) {
  cv::Mat plot(size, size, CV_8UC3, cv::Scalar(30, 30, 30));
  const cv::Point2f c(size / 2.0f, size / 2.0f);
  const float R = size * 0.42f;
  for (int ring = 1; ring <= 4; ++ring) {
    cv::circle(plot, c, static_cast<int>(R * ring / 4), cv::Scalar(90, 90, 90), 1, cv::LINE_AA);
  }
  for (int spoke = 0; spoke < 8; ++spoke) {
    const double a = spoke * M_PI / 4;
    cv::line(plot, c, c + cv::Point2f(R * std::cos(a), -R * std::sin(a)), cv::Scalar(70, 70, 70), 1);
  }
  auto at = [&](const ApproachDirection& v) {
    const float r = static_cast<float>(R * v.phi / phi_max);
    return c + cv::Point2f(r * static_cast<float>(std::cos(v.theta)), -r * static_cast<float>(std::sin(v.theta)));
  };
  std::vector<double> values;
  for (const auto& p : points) values.push_back(p.value);
  const auto [lo, hi] = ValueRange(values);
  const double span = hi - lo > 1e-6 ? hi - lo : 1.0;
  for (const auto& p : points) {
    cv::circle(plot, at(p.direction), p.ringed ? 4 : 5, QualityColor((p.value - lo) / span), cv::FILLED,
               cv::LINE_AA);
    if (p.ringed) cv::circle(plot, at(p.direction), 5, kWhite, 1, cv::LINE_AA);
  }
  if (best) cv::drawMarker(plot, at(*best), kWhite, cv::MARKER_CROSS, 18, 2);
  // theta = 0 points right: the label sits under the spoke's end, inside.
  const std::string zero = "theta=0";
  int baseline = 0;
  const cv::Size text = cv::getTextSize(zero, cv::FONT_HERSHEY_SIMPLEX, 0.35, 1, &baseline);
  const float x = std::min(c.x + R - text.width, static_cast<float>(size - text.width - 4));
  cv::putText(plot, zero, cv::Point2f(x, c.y + text.height + 6), cv::FONT_HERSHEY_SIMPLEX, 0.35, kWhite, 1,
              cv::LINE_AA);
  for (size_t i = 0; i < legend.size(); ++i) Label(&plot, legend[i], static_cast<int>(i));
  return plot;
}

}  // namespace

void DrawGrasp(const CameraIntrinsics& k, const Pose& X_CG, double width, const GripperConfig& gripper,
               const cv::Scalar& color, cv::Mat* image) {
  const double half = width / 2, y = gripper.finger_width / 2;
  for (double side : {-1.0, 1.0}) {
    cv::Point2f a, b;
    if (ProjectPoint(k, X_CG * Eigen::Vector3d(side * half, -y, 0), &a) &&
        ProjectPoint(k, X_CG * Eigen::Vector3d(side * half, y, 0), &b)) {
      cv::line(*image, a, b, color, 3, cv::LINE_AA);
    }
  }
  cv::Point2f l, r;
  if (ProjectPoint(k, X_CG * Eigen::Vector3d(-half, 0, 0), &l) &&
      ProjectPoint(k, X_CG * Eigen::Vector3d(half, 0, 0), &r)) {
    cv::line(*image, l, r, color, 1, cv::LINE_AA);
  }
  cv::Point2f from, to;
  if (ProjectPoint(k, X_CG * Eigen::Vector3d(0, 0, -0.10), &from) &&
      ProjectPoint(k, X_CG * Eigen::Vector3d(0, 0, 0), &to)) {
    cv::arrowedLine(*image, from, to, kYellow, 2, cv::LINE_AA, 0, 0.2);
  }
}

// The valid depths' range [m] of a depth map (0, 0 when none).
std::pair<double, double> DepthRangeOf(const cv::Mat& depth) {
  double lo = 0, hi = 0;
  bool any = false;
  for (int v = 0; v < depth.rows; ++v) {
    const float* row = depth.ptr<float>(v);
    for (int u = 0; u < depth.cols; ++u) {
      if (!(row[u] > 0.0f) || !std::isfinite(row[u])) continue;
      lo = any ? std::min(lo, static_cast<double>(row[u])) : row[u];
      hi = any ? std::max(hi, static_cast<double>(row[u])) : row[u];
      any = true;
    }
  }
  return {lo, hi};
}

// A colour bar along the bottom of `panel`: `ramp` (CV_8UC3, one row, left to right) stretched
// over the middle of the panel's width, `left` and `right` written at its ends.
void DrawColourBar(const cv::Mat& ramp, const std::string& left, const std::string& right, cv::Mat* panel) {
  const int height = 12, margin = 8, y = panel->rows - height - margin;
  const int x0 = panel->cols / 4, x1 = panel->cols - panel->cols / 4;
  cv::rectangle(*panel, cv::Rect(0, y - 18, panel->cols, height + margin + 18), cv::Scalar(0, 0, 0), cv::FILLED);
  cv::Mat bar;
  cv::resize(ramp, bar, cv::Size(x1 - x0, height), 0, 0, cv::INTER_LINEAR);
  bar.copyTo((*panel)(cv::Rect(x0, y, x1 - x0, height)));
  const int baseline_y = y + height - 1;
  int base = 0;
  const cv::Size left_size = cv::getTextSize(left, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
  cv::putText(*panel, left, cv::Point(std::max(2, x0 - left_size.width - 6), baseline_y), cv::FONT_HERSHEY_SIMPLEX,
              0.45, kWhite, 1, cv::LINE_AA);
  cv::putText(*panel, right, cv::Point(x1 + 6, baseline_y), cv::FONT_HERSHEY_SIMPLEX, 0.45, kWhite, 1, cv::LINE_AA);
}

// The depth colour bar of a panel coloured by ColorizeDepth: far (dark) to near (bright).
void DrawDepthBar(const cv::Mat& depth, const char* what, cv::Mat* panel) {
  const auto [near_m, far_m] = DepthRangeOf(depth);
  if (!(far_m > near_m)) return;
  cv::Mat ramp(1, 256, CV_32FC1);
  for (int i = 0; i < 256; ++i) ramp.at<float>(0, i) = static_cast<float>(far_m + (near_m - far_m) * i / 255.0);
  char left[64], right[64];
  std::snprintf(left, sizeof(left), "%s far %.2f m", what, far_m);
  std::snprintf(right, sizeof(right), "near %.2f m", near_m);
  DrawColourBar(ColorizeDepth(ramp), left, right, panel);
}

std::vector<std::string> DrawSceneOverlay(const Scene& scene, cv::Mat* image) {
  struct Kind {
    cv::Scalar colour;
    const char* name;
    int count = 0;
  };
  Kind kinds[] = {{cv::Scalar(60, 220, 60), "green: objects"},
                  {cv::Scalar(220, 60, 220), "magenta: self mask"},
                  {cv::Scalar(220, 200, 60), "cyan: table surface (gentle slope)"},
                  {cv::Scalar(140, 140, 140), "grey: beyond the table's extent"},
                  {cv::Scalar(60, 220, 220), "yellow: clusters too small"},
                  {cv::Scalar(40, 140, 255), "orange: containers"}};
  const int b = scene.binning;
  const int width = scene.cloud.width;
  std::vector<std::uint8_t> kind(static_cast<size_t>(width) * scene.cloud.height, 255);
  for (int i : scene.object_indices) kind[i] = 0;
  if (!scene.exclusion.empty()) {
    for (size_t i = 0; i < kind.size(); ++i) {
      if (scene.exclusion.data[i] != kNotExcluded) kind[i] = scene.exclusion.data[i];
    }
  }
  for (int i : scene.container_indices) kind[i] = 5;
  for (size_t i = 0; i < kind.size(); ++i) {
    if (kind[i] == 255) continue;
    Kind& k = kinds[kind[i]];
    ++k.count;
    const int u = static_cast<int>(i) % width, v = static_cast<int>(i) / width;
    const cv::Rect block(u * b, v * b, b, b);
    cv::Mat roi = (*image)(block & cv::Rect(0, 0, image->cols, image->rows));
    cv::addWeighted(roi, 0.4, cv::Mat(roi.size(), roi.type(), k.colour), 0.6, 0, roi);
  }
  std::vector<std::string> legend;
  for (const Kind& k : kinds) {
    if (k.count > 0) legend.push_back(std::string(k.name) + " (" + std::to_string(k.count) + " points)");
  }
  // The table's extent, its hull in the table plane, seen through the input camera.
  std::vector<cv::Point> outline;
  for (const Eigen::Vector2d& p_T : scene.table_extent_T) {
    const Eigen::Vector3d p_C = scene.X_CT * Eigen::Vector3d(p_T.x(), p_T.y(), 0.0);
    cv::Point2f px;
    if (!ProjectPoint(scene.intrinsics, p_C, &px)) continue;
    outline.emplace_back(static_cast<int>(std::lround((px.x + 0.5) * b - 0.5)),
                         static_cast<int>(std::lround((px.y + 0.5) * b - 0.5)));
  }
  if (outline.size() >= 3) {
    cv::polylines(*image, outline, true, kWhite, 2, cv::LINE_AA);
    legend.emplace_back("white outline: the table's observed extent (z_T = 0)");
  }
  return legend;
}

cv::Mat RenderPlanFigure(const PlanResult& result, const DepthImage& input, const Pose& X_WC,
                         const PlannerConfig& config, const Scene* scene) {
  const int height = 480;
  cv::Mat left = ColorizeDepth(input.depth);
  char text[160];
  const std::vector<std::string> overlay =
      scene != nullptr && scene->status != SceneStatus::kNoTable ? DrawSceneOverlay(*scene, &left)
                                                                  : std::vector<std::string>{};
  if (result.grasp) {
    DrawGrasp(input.intrinsics, X_WC.inverse() * result.grasp->X_WG, result.grasp->width, config.gripper,
              kGreen, &left);
  }
  left = ResizeToHeight(left, height);
  DrawDepthBar(input.depth, "depth:", &left);
  std::snprintf(text, sizeof(text), "input depth  method=%s  status=%s", ToString(result.method),
                ToString(result.status));
  Label(&left, text);
  int row = 1;
  if (result.grasp) {
    std::snprintf(text, sizeof(text), "green gripper: best grasp q=%.2f width=%.3f m", result.grasp->quality,
                  result.grasp->width);
    Label(&left, text, row++);
    Label(&left, "yellow arrow: approach, the last 10 cm to the grasp", row++);
  }
  for (const std::string& line : overlay) Label(&left, line, row++);

  cv::Mat middle;
  if (!result.view_depth.empty()) {
    middle = ColorizeDepth(result.view_depth);
    if (!result.view_quality.empty()) {
      cv::Mat q8, heat, up;
      result.view_quality.convertTo(q8, CV_8UC1, 255.0);
      cv::resize(q8, up, middle.size(), 0, 0, cv::INTER_NEAREST);
      cv::applyColorMap(up, heat, cv::COLORMAP_JET);
      cv::Mat mask = up > 12;
      cv::Mat blended;
      cv::addWeighted(middle, 0.45, heat, 0.55, 0, blended);
      blended.copyTo(middle, mask);
    }
    for (size_t i = result.grasps.size(); i-- > 0;) {
      const Pose X_VG = result.X_WV.inverse() * result.grasps[i].X_WG;
      DrawGrasp(result.view_intrinsics, X_VG, result.grasps[i].width, config.gripper, i == 0 ? kGreen : kRed,
                &middle);
    }
    middle = ResizeToHeight(middle, height);
    if (!result.view_quality.empty()) {
      // The heat's colours, quality 0 to 1 (centres under 0.05 show the depth only).
      cv::Mat q(1, 256, CV_8UC1), heat;
      for (int i = 0; i < 256; ++i) q.at<uchar>(0, i) = static_cast<uchar>(i);
      cv::applyColorMap(q, heat, cv::COLORMAP_JET);
      DrawColourBar(heat, "grasp quality 0", "1", &middle);
    } else {
      DrawDepthBar(result.view_depth, "view depth:", &middle);
    }
    const std::vector<std::string> legend = PlanViewLegend(result);
    for (size_t i = 0; i < legend.size(); ++i) Label(&middle, legend[i], static_cast<int>(i));
  } else {
    middle = cv::Mat(height, height, CV_8UC3, cv::Scalar(0, 0, 0));
    Label(&middle, "no view: " + result.message);
  }
  std::vector<PolarPoint> points;
  for (const auto& d : result.directions) points.push_back({d.direction, d.quality, d.iteration > 0});
  const bool has_best = result.grasp.has_value();
  const cv::Mat right = PolarPlot(points, has_best ? &result.direction : nullptr, config.phi_max, height,
                                  PlanPolarLegend(result.directions, has_best));
  cv::Mat figure;
  cv::hconcat(std::vector<cv::Mat>{left, middle, right}, figure);
  return figure;
}

cv::Mat RenderSeedsFigure(const Scene& scene, const std::vector<DirectionSeed>& seeds, double phi_max) {
  cv::Mat image = ColorizeDepth(scene.depth);
  const Pose X_CT = scene.X_CT;
  std::vector<PolarPoint> points;
  for (const auto& s : seeds) {
    points.push_back({s.direction, static_cast<double>(s.support), false});
    if (s.pixel_index < 0) continue;
    cv::Point2f a, b;
    if (ProjectPoint(scene.intrinsics, X_CT * s.p_T, &a) &&
        ProjectPoint(scene.intrinsics, X_CT * (s.p_T + 0.04 * s.n_T), &b)) {
      cv::circle(image, a, 4, kGreen, cv::FILLED, cv::LINE_AA);
      cv::arrowedLine(image, a, b, kYellow, 2, cv::LINE_AA, 0, 0.25);
    }
  }
  image = ResizeToHeight(image, 480);
  Label(&image, "seeds: source points (green) and smoothed normals (yellow, 4 cm)");
  const cv::Mat polar = PolarPlot(points, nullptr, phi_max, 480, SeedsPolarLegend(seeds));
  cv::Mat figure;
  cv::hconcat(image, polar, figure);
  return figure;
}

std::vector<std::string> PlanPolarLegend(const std::vector<EvaluatedDirection>& directions, bool has_best) {
  std::vector<std::string> lines = {"directions (r = phi/phi_max)"};
  const bool any_cem = std::any_of(directions.begin(), directions.end(),
                                   [](const EvaluatedDirection& d) { return d.iteration > 0; });
  lines.push_back(any_cem ? "filled: seeds, ringed: CEM iterations" : "filled: candidates");
  if (!directions.empty()) {
    std::vector<double> q;
    for (const auto& d : directions) q.push_back(d.quality);
    lines.push_back(ColourLine("quality", q, "%.3f"));
  }
  if (has_best) lines.push_back("cross: chosen direction");
  return lines;
}

std::vector<std::string> PlanViewLegend(const PlanResult& result) {
  char text[160];
  std::vector<std::string> lines;
  std::snprintf(text, sizeof(text), "chosen view theta=%.2f phi=%.2f", result.direction.theta,
                result.direction.phi);
  lines.emplace_back(text);
  std::snprintf(text, sizeof(text), "top-%d quality %.3f (heat: max over angle/depth)", result.k,
                result.direction_quality);
  lines.emplace_back(text);
  if (result.grasps.size() > 2) {
    std::snprintf(text, sizeof(text), "green: best grasp, red: grasps 2-%zu", result.grasps.size());
    lines.emplace_back(text);
  } else if (result.grasps.size() == 2) {
    lines.emplace_back("green: best grasp, red: grasp 2");
  } else if (result.grasps.size() == 1) {
    lines.emplace_back("green: best grasp");
  }
  if (!result.grasps.empty()) lines.emplace_back("yellow arrows: approach, the last 10 cm");
  return lines;
}

std::vector<std::string> SeedsPolarLegend(const std::vector<DirectionSeed>& seeds) {
  char text[96];
  std::snprintf(text, sizeof(text), "%zu seed directions (r = phi/phi_max)", seeds.size());
  std::vector<std::string> lines = {text};
  if (!seeds.empty()) {
    std::vector<double> support;
    for (const auto& s : seeds) support.push_back(s.support);
    lines.push_back(ColourLine("support", support, "%.0f") + " normals");
  }
  return lines;
}

std::string DepthPreviewLegend(double near_m, double far_m, bool valid) {
  if (!valid) return "depth: no valid pixels";
  char text[128];
  std::snprintf(text, sizeof(text), "depth %.3f m (bright) .. %.3f m (dark); black: none", near_m, far_m);
  return text;
}

cv::Mat RenderDepthPreview(const cv::Mat& depth_m) {
  const cv::Mat valid = depth_m > 0;  // NaN compares false: missing
  double near_m = 0.0, far_m = 0.0;
  const bool any = cv::countNonZero(valid) > 0;
  if (any) cv::minMaxLoc(depth_m, &near_m, &far_m, nullptr, nullptr, valid);
  cv::Mat picture = ColorizeDepth(depth_m);
  if (picture.cols < 320) {
    picture = ResizeToHeight(picture, (picture.rows * 320 + picture.cols - 1) / picture.cols);
  }
  // The colour bar: a ramp from the nearest to the farthest depth through
  // the same colouring, so its colours are the picture's.
  const int bar_height = 16, text_height = 24;
  cv::Mat1f ramp(1, picture.cols);
  for (int u = 0; u < ramp.cols; ++u) {
    ramp(0, u) = static_cast<float>(any ? near_m + (far_m - near_m) * u / std::max(1, ramp.cols - 1) : 0.0);
  }
  cv::Mat bar;
  cv::resize(ColorizeDepth(ramp), bar, cv::Size(picture.cols, bar_height), 0, 0, cv::INTER_NEAREST);
  cv::Mat caption(text_height, picture.cols, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::putText(caption, DepthPreviewLegend(near_m, far_m, any), cv::Point(4, 17), cv::FONT_HERSHEY_SIMPLEX,
              picture.cols < 420 ? 0.33 : 0.45, kWhite, 1, cv::LINE_AA);
  cv::Mat out;
  cv::vconcat(std::vector<cv::Mat>{picture, bar, caption}, out);
  return out;
}

std::string ColorPreviewPath(const std::string& depth_path) {
  std::filesystem::path p(depth_path);
  p.replace_extension(".color.png");
  return p.string();
}

}  // namespace gads::cli
