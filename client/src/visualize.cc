#include "visualize.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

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

// Polar plot: radius = phi / phi_max, angle = theta (x_T to the right, y_T up).
cv::Mat PolarPlot(const std::vector<EvaluatedDirection>& directions, const ApproachDirection* best,
                  double phi_max, int size) {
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
  // Colours span the qualities seen (blue = lowest, red = highest).
  double lo = 1.0, hi = 0.0;
  for (const auto& d : directions) {
    lo = std::min(lo, d.quality);
    hi = std::max(hi, d.quality);
  }
  const double span = hi - lo > 1e-6 ? hi - lo : 1.0;
  for (const auto& d : directions) {
    cv::circle(plot, at(d.direction), d.iteration == 0 ? 5 : 4, QualityColor((d.quality - lo) / span),
               cv::FILLED, cv::LINE_AA);
    if (d.iteration > 0) cv::circle(plot, at(d.direction), 5, kWhite, 1, cv::LINE_AA);
  }
  if (best) cv::drawMarker(plot, at(*best), kWhite, cv::MARKER_CROSS, 18, 2);
  cv::putText(plot, "theta=0", c + cv::Point2f(R + 4, 4), cv::FONT_HERSHEY_SIMPLEX, 0.35, kWhite, 1);
  Label(&plot, "directions (r = phi/phi_max)");
  Label(&plot, "filled: seeds, ringed: CEM", 1);
  if (!directions.empty()) {
    char text[96];
    std::snprintf(text, sizeof(text), "colour: quality %.3f (blue) .. %.3f (red)", lo, hi);
    Label(&plot, text, 2);
  }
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

cv::Mat RenderPlanFigure(const PlanResult& result, const DepthImage& input, const Pose& X_WC,
                         const PlannerConfig& config) {
  const int height = 480;
  cv::Mat left = ColorizeDepth(input.depth);
  char text[160];
  if (result.grasp) {
    DrawGrasp(input.intrinsics, X_WC.inverse() * result.grasp->X_WG, result.grasp->width, config.gripper,
              kGreen, &left);
  }
  left = ResizeToHeight(left, height);
  std::snprintf(text, sizeof(text), "input depth  method=%s  status=%s", ToString(result.method),
                ToString(result.status));
  Label(&left, text);
  if (result.grasp) {
    std::snprintf(text, sizeof(text), "grasp q=%.2f width=%.3f m", result.grasp->quality, result.grasp->width);
    Label(&left, text, 1);
  }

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
    std::snprintf(text, sizeof(text), "chosen view theta=%.2f phi=%.2f", result.direction.theta, result.direction.phi);
    Label(&middle, text);
    std::snprintf(text, sizeof(text), "top-%d quality %.3f (heat: max over angle/depth)", result.k,
                  result.direction_quality);
    Label(&middle, text, 1);
  } else {
    middle = cv::Mat(height, height, CV_8UC3, cv::Scalar(0, 0, 0));
    Label(&middle, "no view: " + result.message);
  }
  const cv::Mat right = PolarPlot(result.directions, result.grasp ? &result.direction : nullptr,
                                  config.phi_max, height);
  cv::Mat figure;
  cv::hconcat(std::vector<cv::Mat>{left, middle, right}, figure);
  return figure;
}

cv::Mat RenderSeedsFigure(const Scene& scene, const std::vector<DirectionSeed>& seeds, double phi_max) {
  cv::Mat image = ColorizeDepth(scene.depth);
  const Pose X_CT = scene.X_CT;
  std::vector<EvaluatedDirection> directions;
  for (const auto& s : seeds) {
    directions.push_back({s.direction, 1.0, 0});
    if (s.pixel_index < 0) continue;
    cv::Point2f a, b;
    if (ProjectPoint(scene.intrinsics, X_CT * s.p_T, &a) &&
        ProjectPoint(scene.intrinsics, X_CT * (s.p_T + 0.04 * s.n_T), &b)) {
      cv::circle(image, a, 4, kGreen, cv::FILLED, cv::LINE_AA);
      cv::arrowedLine(image, a, b, kYellow, 2, cv::LINE_AA, 0, 0.25);
    }
  }
  image = ResizeToHeight(image, 480);
  Label(&image, "seeds: source points and smoothed normals");
  const cv::Mat polar = PolarPlot(directions, nullptr, phi_max, 480);
  cv::Mat figure;
  cv::hconcat(image, polar, figure);
  return figure;
}

}  // namespace gads::cli
