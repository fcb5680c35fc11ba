#pragma once
// Stewart (Gough) platform geometry and mass description, pose conventions and the
// platform-pose -> joint-point map. Paper 002 (Zhao et al., TCAC), Appendix (A1)-(A25).
//
// Frames and conventions (see docs/stewart_kinematics.md):
// - W: base (world) frame, z up, base joint plane z = 0, origin at the base centre.
// - P: platform frame, origin at the platform centre (the point whose position is X, Y, Z),
//   z along the platform normal. At the home pose P = W translated by neutral_height along z.
// - Pose q = [X, Y, Z, beta, gamma, delta]: p_WP = [X, Y, neutral_height + Z] (Z is an
//   offset from the neutral height, as the paper's q(0), qd are offsets from home), and
//   R_WP = Ry(gamma) Rx(beta) Rz(delta) (the Appendix convention, read from (A7)-(A15)).
// - Legs are numbered 1..6 and stored in columns 0..5.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace fbsim::control {

using StewartVector6 = Eigen::Matrix<double, 6, 1>;
using StewartMatrix6 = Eigen::Matrix<double, 6, 6>;
using StewartPoints = Eigen::Matrix<double, 3, 6>;  ///< column i = a point of leg i+1

/// Thrown when a geometry description is missing, malformed or physically invalid.
class StewartGeometryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Thrown when a kinematic map is evaluated at (or too close to) a singularity.
class StewartSingularityError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Parameters of the 3-6 platform of the paper's Appendix (Lebret, Liu, Lewis 1993).
/// Base joints (A1)-(A6): a hexagon on a circle of radius sqrt((b^2 + b d + d^2) / 3) whose
/// sides alternate b (between legs 1-2, 3-4, 5-6) and d (between legs 2-3, 4-5, 6-1).
/// Platform (A7)-(A15): equilateral triangle of side a, vertices at radius a/sqrt3 and
/// angles pi/3 (legs 1, 2), pi (legs 3, 4), -pi/3 (legs 5, 6) in P.
struct Lebret36Parameters {
  double a = 0.0;  ///< [m] platform triangle side
  double b = 0.0;  ///< [m] base hexagon side between the two legs of a pair
  double d = 0.0;  ///< [m] base hexagon side between neighbouring pairs
};

/// Base joints p_WB (z = 0) of the Appendix 3-6 platform, read from (A1)-(A6).
StewartPoints lebret36BaseJoints(const Lebret36Parameters& params);
/// Platform joints p_PT of the Appendix 3-6 platform, read from (A7)-(A15).
StewartPoints lebret36PlatformJoints(const Lebret36Parameters& params);

/// One part of a leg (lower = cylinder attached to the base joint, upper = rod attached
/// to the platform joint). Leg frame: z along the leg axis, pointing base -> platform.
struct StewartLegPart {
  double mass = 0.0;                                  ///< [kg]
  Eigen::Vector3d inertia_principal = Eigen::Vector3d::Zero();  ///< [kg m^2] about the COM, leg frame (Ix, Iy, Iz=axial)
  double length = 0.0;                                ///< [m] along the leg axis
  /// [m] COM distance along the axis from the part's own joint: from the base joint for
  /// the lower part, from the platform joint for the upper part.
  double com_from_joint = 0.0;
};

/// Constant description of one Stewart platform (geometry and masses).
struct StewartGeometry {
  std::string name;   ///< preset name
  std::string notes;  ///< where the numbers come from, choices made
  StewartPoints p_WB = StewartPoints::Zero();  ///< [m] base joint points in W (z = 0)
  StewartPoints p_PT = StewartPoints::Zero();  ///< [m] platform joint points in P
  double neutral_height = 0.0;                 ///< [m] height of the platform centre at home (q = 0)
  double platform_mass = 0.0;                  ///< [kg]
  Eigen::Vector3d platform_inertia_principal = Eigen::Vector3d::Zero();  ///< [kg m^2] about COM, axes of P
  Eigen::Vector3d p_PC = Eigen::Vector3d::Zero();  ///< [m] platform COM in P
  StewartLegPart leg_lower;  ///< part attached to the base joint (universal joint in the rigid model)
  StewartLegPart leg_upper;  ///< part attached to the platform joint, slides along the leg (prismatic)
  double leg_length_min = 0.0;  ///< [m] joint-to-joint leg length limits
  double leg_length_max = 0.0;  ///< [m]
  std::optional<Lebret36Parameters> lebret36;  ///< set when the geometry is the Appendix 3-6 platform
};

/// Limits of the geometry validator (docs/reliability.md, "Parsers").
/// Largest condition number sigma_max / sigma_min of J_L at the home pose q = 0 (J_L mixes
/// m/m and m/rad columns, so the number is in those units). The presets have 1.90
/// (mathworks) and 1.93 (lebret36); an exactly singular layout gives 1e15 or more from
/// rounding alone. At 1e6 a leg force solved through J_L^-T still keeps about 10 of the
/// 16 significant digits, and a platform a thousand times smaller than the presets
/// (cond grows about as 1 / platform radius) stays below it.
inline constexpr double kStewartMaxHomeConditionNumber = 1e6;
/// Two joint points closer than this times the spread of their six points count as one.
inline constexpr double kStewartJointCoincidenceTolerance = 1e-9;

/// Mass parameter vector phi = [platform mass, upper-leg part mass, lower-leg part mass]
/// (paper (3), one leg's part masses; all legs equal).
Eigen::Vector3d stewartMassParameters(const StewartGeometry& geometry);

/// Throws StewartGeometryError("stewart geometry '<source>': field '<field>': <problem>"),
/// the form of every geometry message (validator and file reader).
[[noreturn]] void throwStewartGeometryFieldError(const std::string& source, const std::string& field,
                                                 const std::string& problem);
/// A number as the geometry messages print it (17 significant digits).
std::string stewartGeometryNumber(double v);

/// Checks a geometry struct built in code (the geometry file reader, control/parsers/stewart_geometry_file.hpp, runs the same checks).
/// @throws StewartGeometryError naming `source` and the field.
void validateStewartGeometry(const StewartGeometry& geometry, const std::string& source);

/// R_WP = Ry(gamma) Rx(beta) Rz(delta), angles = [beta, gamma, delta] (Appendix convention).
Eigen::Matrix3d stewartRotation(const Eigen::Vector3d& angles);

/// E(angles) with omega_W = E * [beta', gamma', delta']' for R_WP = Ry(gamma) Rx(beta) Rz(delta):
/// E = [Ry(gamma) e_x, e_y, Ry(gamma) Rx(beta) e_z]; det E = cos(beta).
Eigen::Matrix3d stewartAngularVelocityMap(const Eigen::Vector3d& angles);

/// E(angles)^-1 (angle rates from omega_W), in closed form.
/// @throws StewartSingularityError when |cos(beta)| < min_abs_cos_beta (beta = +-pi/2
///   is the singularity of this angle set).
Eigen::Matrix3d stewartInverseAngularVelocityMap(const Eigen::Vector3d& angles,
                                                 double min_abs_cos_beta = 1e-9);

/// Platform centre p_WP = [X, Y, neutral_height + Z].
Eigen::Vector3d stewartPlatformCentre(const StewartGeometry& geometry, const StewartVector6& q);

/// Platform joint points in W: p_WT_i = p_WP + R_WP p_PT_i.
StewartPoints stewartPlatformJointsWorld(const StewartGeometry& geometry, const StewartVector6& q);

}  // namespace fbsim::control
