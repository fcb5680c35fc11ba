#pragma once
// Pinhole camera for the offscreen renderer, settable from a scenario's JSON config.

#include "control/model/serialize.hpp"

#include <Eigen/Geometry>

namespace fbsim::engine {

/// A look-at pinhole camera. World frame W is the simulation's (z up by default).
/// The image is width x height pixels; the vertical field of view spans the height,
/// so the focal length in pixels is f = (height / 2) / tan(fov_y / 2), the same for
/// x and y (square pixels).
struct Camera {
  Eigen::Vector3d p_WC{2.5, -3.0, 1.8};  ///< eye position in W [m]
  Eigen::Vector3d p_WT{0.0, 0.0, 0.5};   ///< point looked at, in W [m]
  Eigen::Vector3d up_W{0.0, 0.0, 1.0};   ///< world direction that appears up in the image
  double fov_y_deg = 45.0;               ///< vertical field of view [deg], in (0, 180)
  int width = 640;                       ///< image width [px]
  int height = 480;                      ///< image height [px]
  double z_near = 0.05;                  ///< near clipping distance [m], > 0
  double z_far = 200.0;                  ///< far clipping distance [m], > z_near

  /// The config keys (control/model/serialize.hpp), in the order they are written; the
  /// rest of the checks (eye on the target, up parallel, fov, size): validateCamera.
  template <class Archive>
  void serialize(Archive& a) {
    a.visit("far", z_far, control::spec::finite());
    a.visit("fov_y_deg", fov_y_deg, control::spec::finite());
    a.visit("height", height);
    a.visit("near", z_near, control::spec::finite());
    a.visit("position", p_WC, control::spec::finite());
    a.visit("target", p_WT, control::spec::finite());
    a.visit("up", up_W, control::spec::finite());
    a.visit("width", width);
  }
};

/// Largest image edge OSMesa accepts (its OSMESA_MAX_WIDTH / OSMESA_MAX_HEIGHT).
inline constexpr int kMaxImageSize = 16384;

/// Checks a camera. @throws std::invalid_argument naming the field and the problem
/// (non-finite vectors, eye on the target, up parallel to the viewing direction,
/// fov outside (0, 180) deg, size outside [1, kMaxImageSize], bad clip distances).
void validateCamera(const Camera& camera);

/// View transform: pose of W in the camera frame C (OpenGL convention: C looks along
/// -z with y up and x to the right). Call validateCamera first.
[[nodiscard]] Eigen::Isometry3d computeX_CW(const Camera& camera);

/// OpenGL perspective projection matrix (column-major like OpenGL) for the camera.
[[nodiscard]] Eigen::Matrix4d computeProjection(const Camera& camera);

/// A camera that sees the whole axis-aligned box box_W: it looks at the box centre from
/// direction `view_dir_W` (from target towards the eye), backed off until the box's
/// bounding sphere fits the smaller field of view, keeping fov and size of `base`.
/// @throws std::invalid_argument if the box is empty or view_dir_W is zero or parallel to base.up_W.
[[nodiscard]] Camera computeCameraFraming(const Eigen::AlignedBox3d& box_W, const Eigen::Vector3d& view_dir_W,
                                          const Camera& base = Camera{});

}  // namespace fbsim::engine
