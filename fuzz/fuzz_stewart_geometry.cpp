// libFuzzer target: the Stewart geometry reader (control/stewart_geometry) on the text of
// a geometry file.
//
// Every input must either give a geometry that keeps the validator's promises (finite,
// positive masses and lengths, legs inside their limits at home, cond(J_L(0)) within the
// limit) or be refused with a StewartGeometryError naming the source; anything else
// escaping, a crash or a hang is a finding.

#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "control/model/stewart_kinematics.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace fc = fbsim::control;
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const fc::StewartGeometry g = fc::stewartGeometryFromText(text, "fuzz.json");
    if (!g.p_WB.allFinite() || !g.p_PT.allFinite() || !(g.platform_mass > 0.0) || !(g.neutral_height > 0.0)) std::abort();
    const double cond = fc::stewartConditionNumber(fc::stewartLegJacobian(g, fc::StewartVector6::Zero()));
    if (!(cond <= fc::kStewartMaxHomeConditionNumber)) std::abort();
    const fc::StewartVector6 L = fc::stewartLegLengths(g, fc::StewartVector6::Zero());
    if (!(L.minCoeff() >= g.leg_length_min) || !(L.maxCoeff() <= g.leg_length_max)) std::abort();
  } catch (const fc::StewartGeometryError& e) {
    if (std::string(e.what()).find("fuzz.json") == std::string::npos) std::abort();
  }
  return 0;
}
