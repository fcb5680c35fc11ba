#include "engine/render/camera.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fbsim::engine {
namespace {

std::string str(const Eigen::Vector3d& v) {
  return "[" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + "]";
}

}  // namespace

void validateCamera(const Camera& camera) {
  if (!camera.p_WC.allFinite()) throw std::invalid_argument("camera: position is not finite: " + str(camera.p_WC));
  if (!camera.p_WT.allFinite()) throw std::invalid_argument("camera: target is not finite: " + str(camera.p_WT));
  if (!camera.up_W.allFinite() || camera.up_W.norm() < 1e-12) {
    throw std::invalid_argument("camera: up must be a finite non-zero vector, got " + str(camera.up_W));
  }
  const Eigen::Vector3d forward = camera.p_WT - camera.p_WC;
  if (forward.norm() < 1e-9) {
    throw std::invalid_argument("camera: position and target coincide at " + str(camera.p_WC));
  }
  // sin of the angle between up and the viewing direction; 1e-6 rad is "parallel".
  if (forward.normalized().cross(camera.up_W.normalized()).norm() < 1e-6) {
    throw std::invalid_argument("camera: up " + str(camera.up_W) + " is parallel to the viewing direction " +
                                str(forward));
  }
  if (!(camera.fov_y_deg > 0.0 && camera.fov_y_deg < 180.0)) {
    throw std::invalid_argument("camera: fov_y_deg must be in (0, 180), got " + std::to_string(camera.fov_y_deg));
  }
  if (camera.width < 1 || camera.width > kMaxImageSize || camera.height < 1 || camera.height > kMaxImageSize) {
    throw std::invalid_argument("camera: image size must be in [1, " + std::to_string(kMaxImageSize) +
                                "] per edge, got " + std::to_string(camera.width) + "x" +
                                std::to_string(camera.height));
  }
  if (!(camera.z_near > 0.0 && std::isfinite(camera.z_far) && camera.z_far > camera.z_near)) {
    throw std::invalid_argument("camera: need 0 < near < far (finite), got near " + std::to_string(camera.z_near) +
                                ", far " + std::to_string(camera.z_far));
  }
}

Eigen::Isometry3d computeX_CW(const Camera& camera) {
  const Eigen::Vector3d z_C = (camera.p_WC - camera.p_WT).normalized();  // camera looks along -z_C
  const Eigen::Vector3d x_C = camera.up_W.cross(z_C).normalized();
  const Eigen::Vector3d y_C = z_C.cross(x_C);
  Eigen::Matrix3d R_WC;
  R_WC << x_C, y_C, z_C;
  Eigen::Isometry3d X_WC = Eigen::Isometry3d::Identity();
  X_WC.linear() = R_WC;
  X_WC.translation() = camera.p_WC;
  return X_WC.inverse();
}

Eigen::Matrix4d computeProjection(const Camera& camera) {
  const double f = 1.0 / std::tan(0.5 * camera.fov_y_deg * std::numbers::pi / 180.0);
  const double aspect = static_cast<double>(camera.width) / static_cast<double>(camera.height);
  const double n = camera.z_near;
  const double fa = camera.z_far;
  Eigen::Matrix4d P = Eigen::Matrix4d::Zero();  // same matrix as gluPerspective
  P(0, 0) = f / aspect;
  P(1, 1) = f;
  P(2, 2) = (fa + n) / (n - fa);
  P(2, 3) = 2.0 * fa * n / (n - fa);
  P(3, 2) = -1.0;
  return P;
}

Camera computeCameraFraming(const Eigen::AlignedBox3d& box_W, const Eigen::Vector3d& view_dir_W,
                            const Camera& base) {
  if (box_W.isEmpty() || !box_W.min().allFinite() || !box_W.max().allFinite()) {
    throw std::invalid_argument("computeCameraFraming: the box is empty or not finite");
  }
  if (!view_dir_W.allFinite() || view_dir_W.norm() < 1e-12) {
    throw std::invalid_argument("computeCameraFraming: view direction must be non-zero, got " + str(view_dir_W));
  }
  Camera camera = base;
  const double radius = std::max(0.5 * box_W.diagonal().norm(), 1e-3);
  const double half_fov_y = 0.5 * base.fov_y_deg * std::numbers::pi / 180.0;
  const double aspect = static_cast<double>(base.width) / static_cast<double>(base.height);
  const double half_fov_x = std::atan(std::tan(half_fov_y) * aspect);
  const double half_fov = std::min(half_fov_x, half_fov_y);
  const double distance = radius / std::sin(half_fov);  // sphere tangent to the narrower frustum side
  camera.p_WT = box_W.center();
  camera.p_WC = camera.p_WT + distance * view_dir_W.normalized();
  camera.z_near = std::max(1e-3, 0.05 * (distance - radius));
  camera.z_far = 2.0 * (distance + radius) + 1.0;
  validateCamera(camera);
  return camera;
}

}  // namespace fbsim::engine
