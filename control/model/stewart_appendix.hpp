#pragma once
// The paper's Appendix (A1)-(A25): leg lengths and Jacobian of the 3-6 Stewart platform
// (Lebret, Liu, Lewis 1993), coded formula by formula, as printed and with the misprints
// corrected. The general vector form (control/model/stewart_kinematics.hpp) is the reference.
//
// Misprints found (by the derivation in docs/stewart_kinematics.md, confirmed by
// tests/test_stewart_appendix.cpp against the vector form):
//  - (A9):  Z_T1 has sin(beta) sin(gamma) sin(delta + pi/3); the rotation (and the pattern of
//           (A12), (A15)) gives sin(beta) cos(gamma) sin(delta + pi/3). Through Z_T1 this
//           corrupts L1, L2 (A1, A2), the whole rows 1-2 of J, and j_{3..6,6} ((A21), (A24)).
//  - (A19): j_{i,4} (i = 3, 4) has "- dL_i/dY_T2 (a/sqrt3) sin(beta) sin(delta)"; the vertex
//           at angle pi gives dY_T2/dbeta = +(a/sqrt3) sin(beta) sin(delta), so the sign is "+"
//           (the printed (A16), (A22) pattern "- ... sin(delta + theta_k)" is right with
//           theta_2 = pi, but sin(delta + pi) = -sin(delta)).

#include "control/model/stewart_geometry.hpp"

namespace fbsim::control {

/// Which misprints to correct (both false = the Appendix exactly as printed).
struct StewartAppendixCorrections {
  bool fix_A9 = true;   ///< Z_T1: sin(beta) sin(gamma) -> sin(beta) cos(gamma)
  bool fix_A19 = true;  ///< j_{3,4}, j_{4,4}: sign of the dL/dY_T2 term
};

/// Everything the Appendix defines at one pose.
struct StewartAppendixResult {
  Eigen::Matrix3d p_WV = Eigen::Matrix3d::Zero();  ///< column k = [X_Tk, Y_Tk, Z_Tk] (A7)-(A15), vertex k+1
  StewartVector6 L = StewartVector6::Zero();       ///< (A1)-(A6)
  StewartMatrix6 J = StewartMatrix6::Zero();       ///< (A25) with (A16)-(A24): dL/dq
};

/// Evaluates (A1)-(A25) at pose q (q(2) is the offset from `neutral_height`, so the
/// Appendix's p_Z = neutral_height + q(2)).
/// @throws std::invalid_argument when a, b, d or neutral_height are not > 0 or q is not finite.
StewartAppendixResult evaluateStewartAppendix(const Lebret36Parameters& params, double neutral_height,
                                              const StewartVector6& q,
                                              const StewartAppendixCorrections& corrections);

/// The Appendix exactly as printed.
/// @throws std::invalid_argument when `geometry` is not a 3-6 Appendix geometry
///   (geometry.lebret36 empty) or as evaluateStewartAppendix.
StewartAppendixResult evaluateStewartAppendixPrinted(const StewartGeometry& geometry, const StewartVector6& q);

/// The Appendix with all known misprints corrected (equals the vector form).
/// @throws as evaluateStewartAppendixPrinted.
StewartAppendixResult evaluateStewartAppendixCorrected(const StewartGeometry& geometry, const StewartVector6& q);

}  // namespace fbsim::control
