#include "control/model/stewart_appendix.hpp"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace fbsim::control {

StewartAppendixResult evaluateStewartAppendix(const Lebret36Parameters& prm, double neutral_height,
                                              const StewartVector6& q, const StewartAppendixCorrections& fix) {
  if (!(prm.a > 0.0) || !(prm.b > 0.0) || !(prm.d > 0.0) || !(neutral_height > 0.0) ||
      !std::isfinite(prm.a + prm.b + prm.d + neutral_height))
    throw std::invalid_argument("evaluateStewartAppendix: a, b, d and neutral_height must be finite and > 0");
  if (!q.allFinite()) throw std::invalid_argument("evaluateStewartAppendix: pose q is not finite");

  using std::cos;
  using std::sin;
  using std::sqrt;
  const double pi = std::numbers::pi;
  const double s3 = sqrt(3.0);
  const double a = prm.a, b = prm.b, d = prm.d;
  const double pX = q(0), pY = q(1), pZ = neutral_height + q(2);
  const double be = q(3), ga = q(4), de = q(5);  // beta, gamma, delta
  const double k = a / s3;

  // Platform vertices (A7)-(A15).
  const double XT1 = pX + k * (sin(be) * sin(ga) * sin(de + pi / 3) + cos(ga) * cos(de + pi / 3));  // (A7)
  const double YT1 = pY + k * cos(be) * sin(de + pi / 3);                                           // (A8)
  const double ZT1 = fix.fix_A9
                         ? pZ + k * (sin(be) * cos(ga) * sin(de + pi / 3) - sin(ga) * cos(de + pi / 3))  // (A9) corrected
                         : pZ + k * (sin(be) * sin(ga) * sin(de + pi / 3) - sin(ga) * cos(de + pi / 3));  // (A9) as printed
  const double XT2 = pX - k * (sin(be) * sin(ga) * sin(de) + cos(ga) * cos(de));                    // (A10)
  const double YT2 = pY - k * cos(be) * sin(de);                                                    // (A11)
  const double ZT2 = pZ - k * (sin(be) * cos(ga) * sin(de) - sin(ga) * cos(de));                    // (A12)
  const double XT3 = pX + k * (sin(be) * sin(ga) * sin(de - pi / 3) + cos(ga) * cos(de - pi / 3));  // (A13)
  const double YT3 = pY + k * cos(be) * sin(de - pi / 3);                                           // (A14)
  const double ZT3 = pZ + k * (sin(be) * cos(ga) * sin(de - pi / 3) - sin(ga) * cos(de - pi / 3));  // (A15)

  StewartAppendixResult out;
  out.p_WV << XT1, XT2, XT3, YT1, YT2, YT3, ZT1, ZT2, ZT3;

  // Leg lengths (A1)-(A6); "d/2sqrt3" read as d/(2 sqrt3), "b/2sqrt3" as b/(2 sqrt3).
  // Each leg: the differences dx, dy, dz inside the square root.
  double dx[6], dy[6], dz[6];
  dx[0] = XT1 - d / (2 * s3) - b / s3;     dy[0] = YT1 - d / 2;          dz[0] = ZT1;  // (A1)
  dx[1] = XT1 - d / (2 * s3) + b / (2 * s3); dy[1] = YT1 - d / 2 - b / 2; dz[1] = ZT1;  // (A2)
  dx[2] = XT2 + d / s3 + b / (2 * s3);     dy[2] = YT2 - b / 2;          dz[2] = ZT2;  // (A3)
  dx[3] = XT2 + d / s3 + b / (2 * s3);     dy[3] = YT2 + b / 2;          dz[3] = ZT2;  // (A4)
  dx[4] = XT3 - d / (2 * s3) + b / (2 * s3); dy[4] = YT3 + b / 2 + d / 2; dz[4] = ZT3;  // (A5)
  dx[5] = XT3 - d / (2 * s3) - b / s3;     dy[5] = YT3 + d / 2;          dz[5] = ZT3;  // (A6)
  // dL_i/dX_Tk = dx_i / L_i etc. (partials of (A1)-(A6) with respect to their own vertex).
  double Lx[6], Ly[6], Lz[6];
  for (int i = 0; i < 6; ++i) {
    out.L(i) = sqrt(dx[i] * dx[i] + dy[i] * dy[i] + dz[i] * dz[i]);
    Lx[i] = dx[i] / out.L(i);
    Ly[i] = dy[i] / out.L(i);
    Lz[i] = dz[i] / out.L(i);
  }

  for (int i = 0; i < 6; ++i) {
    double j4 = 0.0, j5 = 0.0, j6 = 0.0;
    if (i < 2) {  // i = 1, 2
      j4 = (YT1 - pY) * (Lx[i] * sin(ga) + Lz[i] * cos(ga)) - Ly[i] * k * sin(be) * sin(de + pi / 3);  // (A16)
      j5 = (ZT1 - pZ) * Lx[i] - (XT1 - pX) * Lz[i];                                                  // (A17)
      j6 = (Lx[i] * (XT2 - XT3) + Ly[i] * (YT2 - YT3) + Lz[i] * (ZT2 - ZT3)) / s3;                   // (A18)
    } else if (i < 4) {  // i = 3, 4
      j4 = fix.fix_A19
               ? (YT2 - pY) * (Lx[i] * sin(ga) + Lz[i] * cos(ga)) + Ly[i] * k * sin(be) * sin(de)   // (A19) corrected
               : (YT2 - pY) * (Lx[i] * sin(ga) + Lz[i] * cos(ga)) - Ly[i] * k * sin(be) * sin(de);  // (A19) as printed
      j5 = (ZT2 - pZ) * Lx[i] - (XT2 - pX) * Lz[i];                                // (A20)
      j6 = (Lx[i] * (XT3 - XT1) + Ly[i] * (YT3 - YT1) + Lz[i] * (ZT3 - ZT1)) / s3;  // (A21)
    } else {  // i = 5, 6
      j4 = (YT3 - pY) * (Lx[i] * sin(ga) + Lz[i] * cos(ga)) - Ly[i] * k * sin(be) * sin(de - pi / 3);  // (A22)
      j5 = (ZT3 - pZ) * Lx[i] - (XT3 - pX) * Lz[i];                                                  // (A23)
      j6 = (Lx[i] * (XT1 - XT2) + Ly[i] * (YT1 - YT2) + Lz[i] * (ZT1 - ZT2)) / s3;                   // (A24)
    }
    out.J.row(i) << Lx[i], Ly[i], Lz[i], j4, j5, j6;  // (A25)
  }
  return out;
}

namespace {
const Lebret36Parameters& requireLebret(const StewartGeometry& g, const char* fn) {
  if (!g.lebret36)
    throw std::invalid_argument(std::string(fn) + ": geometry '" + g.name +
                                "' is not the Appendix 3-6 platform (no appendix_3_6 parameters)");
  return *g.lebret36;
}
}  // namespace

StewartAppendixResult evaluateStewartAppendixPrinted(const StewartGeometry& g, const StewartVector6& q) {
  StewartAppendixCorrections none;
  none.fix_A9 = false;
  none.fix_A19 = false;
  return evaluateStewartAppendix(requireLebret(g, "evaluateStewartAppendixPrinted"), g.neutral_height, q, none);
}

StewartAppendixResult evaluateStewartAppendixCorrected(const StewartGeometry& g, const StewartVector6& q) {
  return evaluateStewartAppendix(requireLebret(g, "evaluateStewartAppendixCorrected"), g.neutral_height, q, {});
}

}  // namespace fbsim::control
