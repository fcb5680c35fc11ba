#include "engine/stewart_model.hpp"

#include "control/model/stewart_dynamics.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "engine/bullet_conversions.hpp"
#include "engine/errors.hpp"
#include "engine/sdf_model.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyPoint2Point.h>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <sstream>

namespace fbsim::engine {
namespace {

using control::StewartGeometry;
using control::StewartVector6;

// Each leg is its own multibody (cross, lower part, upper part): the constraint solver's
// cost per row grows with the number of links of the bodies it touches, so six 3-link
// bodies are several times cheaper than one 18-link body (docs/stewart.md).
constexpr int kLinksPerLeg = 3;
constexpr int kCross = 0;
constexpr int kLower = 1;
constexpr int kUpper = 2;

// Leg frames at zero joint angles (z along the home-pose leg direction u0, x = a1 the
// first, base-fixed universal-joint axis, horizontal; y = a2 = u0 x a1 the second): the
// model layer's definition, shared with the analytic dynamics.
std::array<Eigen::Matrix3d, 6> legFrames(const StewartGeometry& g) { return control::stewartUniversalJointFrames(g); }

// Universal-joint angles that point leg i along u_W: R_W_leg0 Rx(t1) Ry(t2) e_z = u_W.
// Rx(t1) Ry(t2) e_z = [sin t2, -sin t1 cos t2, cos t1 cos t2].
Eigen::Vector2d universalAngles(const Eigen::Matrix3d& R_W_leg0, const Eigen::Vector3d& u_W, int leg) {
  const Eigen::Vector3d d = R_W_leg0.transpose() * u_W;
  if (std::abs(d.x()) > 1.0 - 1e-9) {
    std::ostringstream os;
    os << "stewart: leg " << leg + 1 << " is aligned with its universal joint's first axis (gimbal lock)";
    throw ModelError(os.str());
  }
  return {std::atan2(-d.y(), d.z()), std::asin(std::clamp(d.x(), -1.0, 1.0))};
}

MultiBody buildLeg(const StewartGeometry& g, const Eigen::Matrix3d& R, int i, World& world,
                   const StewartModelOptions& options) {
  auto body = std::make_unique<btMultiBody>(kLinksPerLeg, 0.0, btVector3(0, 0, 0), true, false);
  body->setBaseWorldTransform(btTransform::getIdentity());
  const double c_lower = g.leg_lower.com_from_joint;
  const double c_upper = g.leg_upper.com_from_joint;
  const std::string leg = "leg" + std::to_string(i + 1);
  const btVector3 cross_I(options.cross_inertia, options.cross_inertia, options.cross_inertia);
  const btQuaternion same(0, 0, 0, 1);
  // Cross: rotates about a1 (x of the leg frame) at B_i; COM at the joint centre.
  body->setupRevolute(kCross, options.cross_mass, cross_I, -1, toBtQuat(R.transpose()), btVector3(1, 0, 0),
                      toBt(Eigen::Vector3d(g.p_WB.col(i))), btVector3(0, 0, 0), true);
  // Lower part: rotates about a2 (y, carried by the cross); COM c_lower up the leg.
  body->setupRevolute(kLower, g.leg_lower.mass, toBt(g.leg_lower.inertia_principal), kCross, same, btVector3(0, 1, 0),
                      btVector3(0, 0, 0), btVector3(0, 0, c_lower), true);
  // Upper part: slides along z; pivot at the base joint, so the coordinate is the
  // joint-to-joint length L and the COM sits at L - c_upper from the base joint.
  body->setupPrismatic(kUpper, g.leg_upper.mass, toBt(g.leg_upper.inertia_principal), kLower, same, btVector3(0, 0, 1),
                       btVector3(0, 0, -c_lower), btVector3(0, 0, -c_upper), true);
  std::vector<LinkInfo> links(1 + kLinksPerLeg);
  links[0] = {leg + "_base", -1, Eigen::Isometry3d::Identity(), 0.0, {}};
  links[1 + kCross] = {leg + "_cross", kCross, Eigen::Isometry3d::Identity(), options.cross_mass, {}};
  links[1 + kLower] = {leg + "_lower", kLower, Eigen::Isometry3d::Identity(), g.leg_lower.mass, {}};
  links[1 + kUpper] = {leg + "_upper", kUpper, Eigen::Isometry3d::Identity(), g.leg_upper.mass, {}};
  // Visuals in each COM frame (assets/meshes, frames in assets/meshes/README.md): each
  // part drawn from its own joint along the leg axis, radii from the axial inertias.
  const std::filesystem::path meshes = options.meshes_dir;
  const double r_lower = std::max(std::sqrt(2.0 * g.leg_lower.inertia_principal.z() / g.leg_lower.mass), 0.03);
  const double r_upper = std::max(std::sqrt(2.0 * g.leg_upper.inertia_principal.z() / g.leg_upper.mass), 0.02);
  Geometry cross{Mesh{(meshes / "ujoint_block.stl").string(), Eigen::Vector3d::Constant(0.22)},
                 Eigen::Isometry3d::Identity(), {0.25, 0.25, 0.28, 1.0}, "joint"};
  Geometry lower{Mesh{(meshes / "stewart_leg_lower.stl").string(), Eigen::Vector3d(2.5 * r_lower, 2.5 * r_lower, g.leg_lower.length)},
                 Eigen::Isometry3d::Identity(), {0.75, 0.55, 0.2, 1.0}, "lower"};
  lower.X_LG.translation() = Eigen::Vector3d(0, 0, -c_lower);
  Geometry upper{Mesh{(meshes / "stewart_leg_upper.stl").string(), Eigen::Vector3d(2 * r_upper, 2 * r_upper, g.leg_upper.length)},
                 Eigen::Isometry3d::Identity(), {0.8, 0.8, 0.82, 1.0}, "upper"};
  upper.X_LG.translation() = Eigen::Vector3d(0, 0, c_upper - g.leg_upper.length);
  links[1 + kCross].visuals.push_back(cross);
  links[1 + kLower].visuals.push_back(lower);
  links[1 + kUpper].visuals.push_back(upper);
  btMultiBody* raw = world.addMultiBody(std::move(body));
  // Only the upper part needs an island collider: its constraint is the leg's only one,
  // and Bullet joins every link of a multibody into the island of its colliders.
  world.addIslandCollider(raw, kUpper);
  return MultiBody(raw, std::move(links), {leg + "_u1", leg + "_u2", leg + "_prismatic"}, {kCross, kLower, kUpper});
}

std::vector<MultiBody> buildLegs(const StewartGeometry& g, const std::array<Eigen::Matrix3d, 6>& R_W_leg0, World& world,
                                 const StewartModelOptions& options) {
  std::vector<MultiBody> legs;
  for (int i = 0; i < 6; ++i) legs.push_back(buildLeg(g, R_W_leg0[static_cast<std::size_t>(i)], i, world, options));
  return legs;
}

MultiBody buildPlatform(const StewartGeometry& g, World& world, const StewartModelOptions& options) {
  auto body = std::make_unique<btMultiBody>(0, g.platform_mass, toBt(g.platform_inertia_principal), false, false);
  btMultiBody* raw = world.addMultiBody(std::move(body));
  world.addIslandCollider(raw, -1);
  std::vector<LinkInfo> links(1);
  links[0].name = "platform";
  links[0].bt_link = -1;
  links[0].mass = g.platform_mass;
  // Link frame P in the COM frame C (axes of P are the principal axes): X_CP = translation(-p_PC).
  links[0].X_CL.translation() = -g.p_PC;
  double radius = 0.0;
  for (int i = 0; i < 6; ++i) radius = std::max(radius, g.p_PT.col(i).head<2>().norm());
  Geometry plate{Mesh{(std::filesystem::path(options.meshes_dir) / "stewart_platform.stl").string(),
                      Eigen::Vector3d(radius * 1.15, radius * 1.15, 0.12)},
                 Eigen::Isometry3d::Identity(), {0.2, 0.45, 0.8, 1.0}, "platform"};
  links[0].visuals.push_back(plate);
  return MultiBody(raw, std::move(links), {}, {});
}

LoopProjectionOptions projectionOptions(const StewartModelOptions& options) {
  LoopProjectionOptions o;
  o.algebra = options.loop_algebra;
  return o;
}

// The six spherical platform joints as loop constraints: the tip of each upper part
// (c_upper above its COM) and the attachment point p_PT_i (in the platform COM frame,
// p_PT_i - p_PC).
std::vector<LoopConstraint> platformJoints(const StewartGeometry& g, std::vector<MultiBody>& legs,
                                                MultiBody& platform) {
  std::vector<LoopConstraint> c;
  for (int i = 0; i < 6; ++i) {
    LoopConstraint p;
    p.name = "leg" + std::to_string(i + 1) + "_platform_joint";
    p.body_a = &legs[static_cast<std::size_t>(i)].bullet();
    p.link_a = kUpper;
    p.pivot_a = Eigen::Vector3d(0, 0, g.leg_upper.com_from_joint);
    p.body_b = &platform.bullet();
    p.link_b = -1;
    p.pivot_b = g.p_PT.col(i) - g.p_PC;
    c.push_back(p);
  }
  return c;
}

}  // namespace

StewartModel::StewartModel(const StewartGeometry& geometry, World& world, const StewartModelOptions& options)
    : geometry_(geometry),
      R_W_leg0_(legFrames(geometry)),
      legs_(buildLegs(geometry_, R_W_leg0_, world, options)),
      platform_(buildPlatform(geometry_, world, options)),
      loops_(std::make_shared<LoopClosure>(platformJoints(geometry_, legs_, platform_), projectionOptions(options))),
      enforce_leg_limits_(options.enforce_leg_limits) {
  finishConstruction(world, options);
}

// The SDF build: the generic mechanism, and the legs, platform and platform joints taken
// from it (its Bullet constraints are already in the world).
struct StewartModel::SdfParts {
  std::shared_ptr<Mechanism> mechanism;
  std::vector<MultiBody> legs;
  MultiBody platform;
  std::vector<LoopConstraint> joints;
  StewartVector6 offsets;
};

namespace {

void requireClose(double file, double expected, const std::string& what, const std::string& source) {
  if (std::abs(file - expected) > 1e-9 * std::max(1.0, std::abs(expected))) {
    std::ostringstream os;
    os.precision(17);
    os << source << ": " << what << " is " << file << " in the file but " << expected
       << " in the geometry the controllers use";
    throw ModelError(os.str());
  }
}

}  // namespace

StewartModel::StewartModel(const StewartGeometry& geometry, const std::filesystem::path& sdf_file, World& world,
                           const StewartModelOptions& options)
    : StewartModel(geometry, world, options, [&]() {
        const std::string src = sdf_file.string();
        auto mech = std::make_shared<Mechanism>(parseSdfFile(sdf_file), world);
        const MechanismModel& m = mech->model();
        const MechanismPlan& plan = mech->plan();
        if (plan.trees.size() != 7 || mech->numActuated() != 6 || plan.cut_joints.size() != 6)
          throw ModelError(src + ": not a Stewart platform of this project's form (six 3-link legs, a floating "
                                 "platform, six cut platform joints; tools/robot_sdf/make_stewart.cpp)");
        auto link = [&](const std::string& name) {
          const int k = m.linkIndex(name);
          if (k < 0) throw ModelError(src + ": has no link '" + name + "'");
          return k;
        };
        auto joint = [&](const std::string& name) -> const MechanismJoint& {
          const int k = m.jointIndex(name);
          if (k < 0) throw ModelError(src + ": has no joint '" + name + "'");
          return m.joints[static_cast<std::size_t>(k)];
        };
        SdfParts parts{mech, {}, mech->bodies()[6], {}, StewartVector6::Zero()};
        if (plan.trees[6].fixed_base || plan.trees[6].root_link != link("platform"))
          throw ModelError(src + ": the platform must be the floating part");
        const control::StewartPoints p_WT = control::stewartPlatformJointsWorld(geometry, StewartVector6::Zero());
        for (int i = 0; i < 6; ++i) {
          const std::string leg = "leg" + std::to_string(i + 1);
          const MechanismTree& tree = plan.trees[static_cast<std::size_t>(i)];
          if (tree.links.size() != 3 || tree.links[0] != link(leg + "_cross") || tree.links[1] != link(leg + "_lower") ||
              tree.links[2] != link(leg + "_upper"))
            throw ModelError(src + ": tree " + std::to_string(i + 1) + " is not " + leg + "_cross, _lower, _upper");
          for (int c = 0; c < 3; ++c) {
            requireClose(joint(leg + "_u1").origin_M(c), geometry.p_WB(c, i), leg + " base joint coordinate " + std::to_string(c), src);
            requireClose(joint(leg + "_platform_joint").origin_M(c), p_WT(c, i), leg + " platform joint coordinate " + std::to_string(c), src);
          }
          requireClose(m.links[static_cast<std::size_t>(link(leg + "_lower"))].mass, geometry.leg_lower.mass, leg + " lower mass", src);
          requireClose(m.links[static_cast<std::size_t>(link(leg + "_upper"))].mass, geometry.leg_upper.mass, leg + " upper mass", src);
          requireClose(m.links[static_cast<std::size_t>(link(leg + "_cross"))].mass, options.cross_mass, leg + " cross mass", src);
          parts.legs.push_back(mech->bodies()[static_cast<std::size_t>(i)]);
          parts.offsets(i) = (p_WT.col(i) - geometry.p_WB.col(i)).norm();
        }
        const MechanismLink& platform = m.links[static_cast<std::size_t>(link("platform"))];
        requireClose(platform.mass, geometry.platform_mass, "platform mass", src);
        for (int c = 0; c < 3; ++c) {
          requireClose(platform.X_LI.translation()(c), geometry.p_PC(c), "platform COM coordinate " + std::to_string(c), src);
          requireClose(platform.I_I(c, c), geometry.platform_inertia_principal(c), "platform inertia " + std::to_string(c), src);
        }
        parts.joints = mech->loops().constraints();
        return parts;
      }()) {}

StewartModel::StewartModel(const StewartGeometry& geometry, World& world, const StewartModelOptions& options,
                           SdfParts parts)
    : geometry_(geometry),
      R_W_leg0_(legFrames(geometry)),
      mechanism_(std::move(parts.mechanism)),
      prismatic_offset_(parts.offsets),
      legs_(std::move(parts.legs)),
      platform_(parts.platform),
      loops_(std::make_shared<LoopClosure>(std::move(parts.joints), projectionOptions(options))),
      enforce_leg_limits_(options.enforce_leg_limits) {
  finishConstruction(world, options);
}

void StewartModel::finishConstruction(World& world, const StewartModelOptions& options) {
  if (!(options.cross_mass > 0.0) || !(options.cross_inertia > 0.0))
    throw ModelError("stewart: universal-joint cross mass and inertia must be positive");
  double radius = 0.0;
  for (int i = 0; i < 6; ++i) radius = std::max(radius, geometry_.p_WB.col(i).norm());
  Geometry plate{Mesh{(std::filesystem::path(options.meshes_dir) / "stewart_base_plate.stl").string(),
                      Eigen::Vector3d(radius * 1.15, radius * 1.15, 0.1)},
                 Eigen::Isometry3d::Identity(), {0.35, 0.35, 0.38, 1.0}, "base"};
  base_visuals_.push_back(plate);
  setTaskState(options.q_initial, StewartVector6::Zero());
  // Spherical joints at the platform, solved by Bullet every step; the same joints
  // define the projection (loops_). (The SDF build added its own.)
  if (!mechanism_) {
    const auto& joints = loops_->constraints();
    for (std::size_t k = 0; k < joints.size(); ++k) {
      const auto& c = joints[k];
      if (options.solver_rows == SolverRowAlgebra::kExplicit) {
        // The same rows as Bullet's, M^-1 J^T from loops_ (formed once for all six per step).
        world.addConstraint(std::make_unique<ExplicitPointConstraint>(loops_, static_cast<int>(k)));
      } else {
        world.addConstraint(std::make_unique<btMultiBodyPoint2Point>(c.body_a, c.link_a, c.body_b, c.link_b,
                                                                     toBt(c.pivot_a), toBt(c.pivot_b)));
      }
    }
  } else if (options.solver_rows == SolverRowAlgebra::kExplicit) {
    throw ModelError("stewart: solver_rows explicit needs the hand-built chain (model_file empty); the SDF build "
                     "uses the generic mechanism's constraints");
  }
  if (world.config().solver == ConstraintSolverType::kDirect) {
    // The direct solve closes the six platform joints; a joint limit is unilateral.
    if (options.leg_stroke_limits)
      throw ModelError("stewart: leg_stroke_limits needs a Bullet constraint solver (sequential_impulse or "
                       "mlcp_dantzig); the direct solver solves only the platform joints");
    // The velocity projection's metric is the next solve's M: one factorisation serves both.
    LoopProjectionOptions o = loops_->options();
    o.velocity_metric = VelocityMetric::kProjected;
    loops_->setOptions(o);
    world.setDirectSolve([loops = loops_, erp = world.config().erp](double dt) { loops->solveVelocities(dt, erp); });
  }
  // The platform joints' rows (ExplicitPointConstraint, the direct solve) read the links'
  // world transforms through loops_, which refreshes them when the bodies have moved: the
  // step's own forward-kinematics pass is not needed (World keeps it while any other
  // constraint, such as a stroke limit below, is in the world).
  if (!mechanism_ &&
      (options.solver_rows == SolverRowAlgebra::kExplicit || world.config().solver == ConstraintSolverType::kDirect))
    world.setStepKinematicsOnDemand(true);
  if (options.leg_stroke_limits) {
    for (int i = 0; i < 6; ++i)
      world.addConstraint(std::make_unique<btMultiBodyJointLimitConstraint>(
          &legs_[static_cast<std::size_t>(i)].bullet(), kUpper, geometry_.leg_length_min - prismatic_offset_(i),
          geometry_.leg_length_max - prismatic_offset_(i)));
  }
}

LoopProjectionReport StewartModel::projectLoops(LoopProjection mode) { return loops_->project(mode); }

void StewartModel::setTaskState(const StewartVector6& q, const StewartVector6& qdot) {
  control::StewartKinematicsData data;
  control::computeStewartLegJacobian(geometry_, q, data);
  for (int i = 0; i < 6; ++i) {
    const bool outside = data.L(i) < geometry_.leg_length_min - 1e-12 || data.L(i) > geometry_.leg_length_max + 1e-12;
    if (!(data.L(i) > 0.0) || (enforce_leg_limits_ && outside)) {
      std::ostringstream os;
      os << "stewart: pose q = [" << q.transpose() << "] needs leg " << i + 1 << " of length " << data.L(i)
         << " m, outside its range [" << geometry_.leg_length_min << ", " << geometry_.leg_length_max << "] m";
      throw ModelError(os.str());
    }
  }
  const Eigen::Vector3d omega = data.E * qdot.tail<3>();
  for (int i = 0; i < 6; ++i)
    setLegTip(i, data.p_WT.col(i), qdot.head<3>() + omega.cross(data.r_WT.col(i)));
  btMultiBody& p = platform_.bullet();
  const Eigen::Vector3d p_WC = data.p_WP + data.R_WP * geometry_.p_PC;
  p.setBaseWorldTransform(btTransform(toBtQuat(data.R_WP), toBt(p_WC)));
  p.setBaseVel(toBt(Eigen::Vector3d(qdot.head<3>() + omega.cross(data.R_WP * geometry_.p_PC))));
  p.setBaseOmega(toBt(omega));
  btAlignedObjectArray<btQuaternion> w2l;
  btAlignedObjectArray<btVector3> lo;
  p.updateCollisionObjectWorldTransforms(w2l, lo);
}

void StewartModel::setLegTip(int i, const Eigen::Vector3d& p_WT, const Eigen::Vector3d& v_WT) {
  // Tip motion in the leg's joint coordinates: v_T = t1' a1 x l + t2' a2 x l + L' u,
  // with a2 the second universal-joint axis carried by the first rotation.
  const auto& R0 = R_W_leg0_[static_cast<std::size_t>(i)];
  const Eigen::Vector3d l = p_WT - geometry_.p_WB.col(i);
  const double L = l.norm();
  if (!(L > 0.0)) throw ModelError("stewart: leg " + std::to_string(i + 1) + " has zero length");
  const Eigen::Vector3d u = l / L;
  const Eigen::Vector2d t = universalAngles(R0, u, i);
  const Eigen::Vector3d a1 = R0.col(0);
  const Eigen::Vector3d a2 = R0 * Eigen::AngleAxisd(t(0), Eigen::Vector3d::UnitX()).toRotationMatrix().col(1);
  Eigen::Matrix3d J;
  J.col(0) = a1.cross(l);
  J.col(1) = a2.cross(l);
  J.col(2) = u;
  legs_[static_cast<std::size_t>(i)].setState(Eigen::Vector3d(t(0), t(1), L - prismatic_offset_(i)), J.fullPivLu().solve(v_WT));
}

double StewartModel::projectLegsKinematically() {
  const double before = loopClosureError();
  const btMultiBody& p = platform_.bullet();
  const Eigen::Isometry3d X_WC = toEigen(p.getBaseWorldTransform());
  const Eigen::Vector3d v_WC = toEigen(p.getBaseVel());
  const Eigen::Vector3d omega = toEigen(p.getBaseOmega());
  for (int i = 0; i < 6; ++i) {
    const Eigen::Vector3d r = X_WC.linear() * (geometry_.p_PT.col(i) - geometry_.p_PC);
    setLegTip(i, X_WC.translation() + r, v_WC + omega.cross(r));
  }
  return before;
}

StewartTaskState StewartModel::measureTask(const StewartVector6* previous_q) const {
  const btMultiBody& p = platform_.bullet();
  const Eigen::Isometry3d X_WC = toEigen(p.getBaseWorldTransform());
  const Eigen::Matrix3d R = X_WC.linear();
  const Eigen::Vector3d p_WP = X_WC.translation() - R * geometry_.p_PC;
  StewartTaskState s;
  // R = Ry(gamma) Rx(beta) Rz(delta): row y = [cb sd, cb cd, -sb], column z = [sg cb, -sb, cg cb].
  const double beta = std::atan2(-R(1, 2), std::hypot(R(1, 0), R(1, 1)));
  double gamma = std::atan2(R(0, 2), R(2, 2));
  double delta = std::atan2(R(1, 0), R(1, 1));
  if (previous_q) {
    const double two_pi = 2.0 * std::numbers::pi;
    gamma += two_pi * std::round(((*previous_q)(4) - gamma) / two_pi);
    delta += two_pi * std::round(((*previous_q)(5) - delta) / two_pi);
  }
  s.q << p_WP.x(), p_WP.y(), p_WP.z() - geometry_.neutral_height, beta, gamma, delta;
  s.omega_W = toEigen(p.getBaseOmega());
  s.v_WP = toEigen(p.getBaseVel()) - s.omega_W.cross(R * geometry_.p_PC);
  s.qdot.head<3>() = s.v_WP;
  s.qdot.tail<3>() = control::stewartInverseAngularVelocityMap(s.q.tail<3>()) * s.omega_W;
  return s;
}

StewartVector6 StewartModel::legLengths() const {
  StewartVector6 L;
  for (int i = 0; i < 6; ++i) L(i) = legs_[static_cast<std::size_t>(i)].bullet().getJointPos(kUpper) + prismatic_offset_(i);
  return L;
}

StewartVector6 StewartModel::legRates() const {
  StewartVector6 Ld;
  for (int i = 0; i < 6; ++i) Ld(i) = legs_[static_cast<std::size_t>(i)].bullet().getJointVel(kUpper);
  return Ld;
}

double StewartModel::loopClosureError() const {
  const btTransform X_WC = platform_.bullet().getBaseWorldTransform();
  double worst = 0.0;
  for (int i = 0; i < 6; ++i) {
    const btVector3 tip = legs_[static_cast<std::size_t>(i)].bullet().localPosToWorld(kUpper, btVector3(0, 0, geometry_.leg_upper.com_from_joint));
    const btVector3 attach = X_WC * toBt(Eigen::Vector3d(geometry_.p_PT.col(i) - geometry_.p_PC));
    worst = std::max(worst, static_cast<double>((tip - attach).length()));
  }
  return worst;
}

void StewartModel::addLegForces(const StewartVector6& tau) {
  for (int i = 0; i < 6; ++i) legs_[static_cast<std::size_t>(i)].bullet().addJointTorque(kUpper, tau(i));
}

void StewartModel::appendPlacedVisuals(std::vector<PlacedGeometry>& out) const {
  if (mechanism_) {
    mechanism_->appendPlacedVisuals(out);
    return;
  }
  for (const auto& g : base_visuals_) out.push_back(PlacedGeometry{&g, g.X_LG});
  for (const auto& leg : legs_) leg.appendPlacedVisuals(out);
  platform_.appendPlacedVisuals(out);
}

}  // namespace fbsim::engine
