// libFuzzer target: the URDF loader (engine/urdf_model) on the text of a URDF file.
//
// Every input must either parse into a model that keeps the loader's promises (parents
// before children, positive finite masses, finite frames, unit axes, ordered limits) or
// be refused with a ModelError naming the source; anything else escaping, a crash, a leak
// or a hang is a finding. Mesh files are not looked up (require_meshes = false) so that
// the target does not depend on the file system.

#include "engine/errors.hpp"
#include "engine/urdf_model.hpp"

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>

namespace {

bool finite(const Eigen::Isometry3d& X) { return X.matrix().allFinite(); }

void check(const fbsim::engine::UrdfModel& m) {
  using fbsim::engine::JointType;
  if (m.links.empty() || m.joints.size() + 1 != m.links.size()) std::abort();
  for (std::size_t k = 0; k < m.joints.size(); ++k) {
    const auto& j = m.joints[k];
    if (j.child != static_cast<int>(k) + 1 || j.parent < 0 || j.parent >= j.child) std::abort();
    if (!finite(j.X_PJ)) std::abort();
    if (j.movable() && !(std::abs(j.axis_J.norm() - 1.0) < 1e-9)) std::abort();
    if (!std::isfinite(j.lower) || !std::isfinite(j.upper) || !std::isfinite(j.effort) || !std::isfinite(j.velocity))
      std::abort();
    if ((j.type == JointType::kRevolute || j.type == JointType::kPrismatic) && j.lower > j.upper) std::abort();
  }
  for (const auto& l : m.links) {
    if (l.inertial) {
      if (!(l.inertial->mass > 0.0) || !std::isfinite(l.inertial->mass)) std::abort();
      if (!finite(l.inertial->X_LI) || !l.inertial->I_I.allFinite()) std::abort();
    }
    for (const auto* list : {&l.visuals, &l.collisions})
      for (const auto& g : *list)
        if (!finite(g.X_LG)) std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string xml(reinterpret_cast<const char*>(data), size);
  fbsim::engine::UrdfParseOptions options;
  options.require_meshes = false;
  options.fixed_base = (size % 2) == 0;  // both rules for the root, without changing the text
  try {
    check(fbsim::engine::parseUrdfString(xml, "fuzz.urdf", "/nonexistent-fuzz-dir", options));
  } catch (const fbsim::engine::ModelError& e) {
    if (std::string(e.what()).find("fuzz.urdf") == std::string::npos) std::abort();
  }
  return 0;
}
