#include "engine/mechanism.hpp"

#include "engine/bullet_conversions.hpp"
#include "engine/cut_joint_constraint.hpp"
#include "engine/errors.hpp"

#include "control/model/orientation.hpp"

#include <BulletDynamics/Featherstone/btMultiBody.h>

#include <Eigen/QR>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace fbsim::engine {
namespace {

Eigen::Isometry3d frameAt(const Eigen::Matrix3d& R, const Eigen::Vector3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = R;
  X.translation() = p;
  return X;
}

UrdfInertial inertialOf(const MechanismLink& l, const Eigen::Isometry3d& X_UL) {
  UrdfInertial in;
  in.mass = l.mass;
  in.X_LI = X_UL * l.X_LI;
  in.I_I = l.I_I;
  return in;
}

double inverseCondition(const Eigen::MatrixXd& A) {
  if (A.rows() == 0 || A.cols() == 0) return 0.0;
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  const Eigen::VectorXd s = svd.singularValues();
  if (A.rows() < A.cols() || !(s(0) > 0.0)) return 0.0;
  return s(s.size() - 1) / s(0);
}

}  // namespace

Mechanism::Mechanism(MechanismModel model, World& world, const MechanismOptions& options)
    : model_(std::move(model)), options_(options), gravity_(world.config().gravity) {
  validateMechanism(model_);
  plan_ = planMechanism(model_);
  const auto nl = model_.links.size();
  places_.assign(nl, LinkPlace{});
  // Welded links do not move: their SDF frame is their world pose.
  for (int w : plan_.welded_links) {
    places_[static_cast<std::size_t>(w)].X_CL = model_.links[static_cast<std::size_t>(w)].X_ML;
    for (const Geometry& g : model_.links[static_cast<std::size_t>(w)].visuals) {
      welded_visuals_.push_back(g);
      welded_poses_.push_back(model_.links[static_cast<std::size_t>(w)].X_ML);
    }
  }

  // Each tree as a URDF-style description (engine/urdf_model.hpp): the frame U of a
  // child link is placed at its joint's origin with the SDF link's orientation, so the
  // joint axis passes through U's origin as buildMultiBody expects; X_UL is the SDF link
  // frame in U. A joint met from its SDF child side is reversed: its axis is negated, so
  // the Bullet coordinate is still SDFormat's joint position.
  struct BuiltJoint {
    int joint;
    int bt_link;
    int axis_no;  // universal: 0 or 1
  };
  std::vector<std::vector<BuiltJoint>> built(plan_.trees.size());
  for (std::size_t t = 0; t < plan_.trees.size(); ++t) {
    const MechanismTree& tree = plan_.trees[t];
    UrdfModel u;
    u.name = model_.name + "_tree" + std::to_string(t);
    u.source = model_.source;
    std::vector<int> urdf_of_link(nl, -1);
    std::vector<Eigen::Isometry3d> X_MU;  // per URDF link: its frame in the model frame
    std::vector<Eigen::Isometry3d> X_UL;  // per URDF link: SDF link frame in it (identity for crosses)
    BuildOptions bo;
    bo.island_colliders = true;
    if (tree.fixed_base) {
      UrdfLink root;
      root.name = u.name + "_anchor";
      u.links.push_back(root);
      X_MU.push_back(Eigen::Isometry3d::Identity());
      X_UL.push_back(Eigen::Isometry3d::Identity());
      if (tree.anchor != kWorldLink) urdf_of_link[static_cast<std::size_t>(tree.anchor)] = 0;
      bo.fixed_base = true;
    } else {
      const MechanismLink& l = model_.links[static_cast<std::size_t>(tree.root_link)];
      UrdfLink root;
      root.name = l.name;
      root.inertial = inertialOf(l, Eigen::Isometry3d::Identity());
      root.visuals = l.visuals;
      u.links.push_back(root);
      X_MU.push_back(l.X_ML);
      X_UL.push_back(Eigen::Isometry3d::Identity());
      urdf_of_link[static_cast<std::size_t>(tree.root_link)] = 0;
      bo.fixed_base = false;
      bo.X_W_root = l.X_ML;
    }
    auto urdfIndexOf = [&](int link) {
      if (link == kWorldLink) return 0;  // only for a fixed tree anchored at the world
      return urdf_of_link[static_cast<std::size_t>(link)];
    };
    for (std::size_t tj = 0; tj < tree.joints.size(); ++tj) {
      const int k = tree.joints[tj];
      const MechanismJoint& j = model_.joints[static_cast<std::size_t>(k)];
      // Tree direction: from the side already in the tree to the new link.
      const bool forward = !tree.reversed[tj];
      const int from = forward ? j.parent : j.child;
      const int to = forward ? j.child : j.parent;
      const double sign = forward ? 1.0 : -1.0;
      const MechanismLink& child = model_.links[static_cast<std::size_t>(to)];
      const int parent_u = urdfIndexOf(from);
      if (parent_u < 0) throw std::logic_error("Mechanism: tree joint '" + j.name + "' met before its parent");
      const Eigen::Isometry3d X_MUc = frameAt(child.X_ML.linear(), j.origin_M);
      auto addLink = [&](const std::string& name, const std::optional<UrdfInertial>& inertial, const Eigen::Isometry3d& X_MUnew,
                         const Eigen::Isometry3d& X_UnewL, std::vector<Geometry> visuals) {
        UrdfLink ul;
        ul.name = name;
        ul.inertial = inertial;
        ul.visuals = std::move(visuals);
        u.links.push_back(ul);
        X_MU.push_back(X_MUnew);
        X_UL.push_back(X_UnewL);
        return static_cast<int>(u.links.size()) - 1;
      };
      auto addJoint = [&](const std::string& name, JointType type, int parent, int childu, const Eigen::Vector3d& axis_M) {
        UrdfJoint uj;
        uj.name = name;
        uj.type = type;
        uj.parent = parent;
        uj.child = childu;
        uj.X_PJ = X_MU[static_cast<std::size_t>(parent)].inverse() * X_MU[static_cast<std::size_t>(childu)];
        uj.axis_J = X_MU[static_cast<std::size_t>(childu)].linear().transpose() * axis_M;
        u.joints.push_back(uj);
      };
      const Eigen::Isometry3d X_UcL = X_MUc.inverse() * child.X_ML;
      std::vector<Geometry> visuals = child.visuals;
      for (Geometry& g : visuals) g.X_LG = X_UcL * g.X_LG;
      if (j.type == MechanismJointType::kBall) {
        // Three revolutes about the model's x, y, z axes through the joint centre, two light
        // crosses between them (a passive ball: its coordinates are not SDFormat's, only its
        // motion is; gimbal lock at a middle angle of +-90 degrees from the drawn pose).
        UrdfInertial cross = inertialOf(child, X_UcL);
        cross.mass *= options_.universal_cross_fraction;
        cross.I_I *= options_.universal_cross_fraction;
        cross.X_LI = Eigen::Isometry3d::Identity();
        const int c1 = addLink(child.name + "_ball_x", cross, X_MUc, Eigen::Isometry3d::Identity(), {});
        addJoint(j.name + "_x", JointType::kContinuous, parent_u, c1, Eigen::Vector3d::UnitX());
        const int c2 = addLink(child.name + "_ball_y", cross, X_MUc, Eigen::Isometry3d::Identity(), {});
        addJoint(j.name + "_y", JointType::kContinuous, c1, c2, Eigen::Vector3d::UnitY());
        const int c3 = addLink(child.name, inertialOf(child, X_UcL), X_MUc, X_UcL, visuals);
        addJoint(j.name + "_z", JointType::kContinuous, c2, c3, Eigen::Vector3d::UnitZ());
        urdf_of_link[static_cast<std::size_t>(to)] = c3;
        continue;
      }
      if (j.type == MechanismJointType::kUniversal) {
        // Cross on the first axis met (the parent-side axis, or the child-side one when
        // reversed), then the child on the other.
        const Eigen::Vector3d a1 = forward ? j.axis_M : j.axis2_M;
        const Eigen::Vector3d a2 = forward ? j.axis2_M : j.axis_M;
        UrdfInertial cross = inertialOf(child, X_UcL);
        cross.mass *= options_.universal_cross_fraction;
        cross.I_I *= options_.universal_cross_fraction;
        cross.X_LI = Eigen::Isometry3d::Identity();
        const int c1 = addLink(child.name + "_cross", cross, X_MUc, Eigen::Isometry3d::Identity(), {});
        addJoint(j.name + (forward ? "_1" : "_2"), JointType::kRevolute, parent_u, c1, sign * a1);
        built[t].push_back({k, static_cast<int>(u.joints.size()) - 1, forward ? 0 : 1});
        const int c2 = addLink(child.name, inertialOf(child, X_UcL), X_MUc, X_UcL, visuals);
        addJoint(j.name + (forward ? "_2" : "_1"), JointType::kRevolute, c1, c2, sign * a2);
        built[t].push_back({k, static_cast<int>(u.joints.size()) - 1, forward ? 1 : 0});
        urdf_of_link[static_cast<std::size_t>(to)] = c2;
        continue;
      }
      JointType type = JointType::kFixed;
      switch (j.type) {
        case MechanismJointType::kRevolute: type = JointType::kRevolute; break;
        case MechanismJointType::kContinuous: type = JointType::kContinuous; break;
        case MechanismJointType::kPrismatic: type = JointType::kPrismatic; break;
        case MechanismJointType::kFixed: type = JointType::kFixed; break;
        default: throw ModelError(model_.source + ": joint '" + j.name + "' of type " + toString(j.type) + " cannot be in the tree");
      }
      const int c = addLink(child.name, inertialOf(child, X_UcL), X_MUc, X_UcL, visuals);
      addJoint(j.name, type, parent_u, c, sign * j.axis_M);
      built[t].push_back({k, static_cast<int>(u.joints.size()) - 1, 0});
      urdf_of_link[static_cast<std::size_t>(to)] = c;
    }
    bodies_.push_back(buildMultiBody(u, world, bo));
    MultiBody& mb = bodies_.back();
    for (std::size_t l = 0; l < nl; ++l) {
      const int ui = urdf_of_link[l];
      if (ui < 0 || (tree.fixed_base && ui == 0)) continue;  // an anchor link is welded, placed above
      LinkPlace& p = places_[l];
      p.body = static_cast<int>(t);
      p.bt_link = ui - 1;
      p.X_CL = mb.links()[static_cast<std::size_t>(ui)].X_CL * X_UL[static_cast<std::size_t>(ui)];
    }
  }
  // Stacked layout and the actuated joints.
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    body_offset_.push_back(n_);
    n_ += bodies_[b].bullet().getNumDofs() + (bodies_[b].bullet().hasFixedBase() ? 0 : 6);
  }
  for (std::size_t t = 0; t < built.size(); ++t)
    for (const BuiltJoint& bj : built[t]) {
      const MechanismJoint& j = model_.joints[static_cast<std::size_t>(bj.joint)];
      if (!j.actuated) continue;
      const btMultiBody& b = bodies_[t].bullet();
      actuated_.push_back(bj.joint);
      actuated_dof_.emplace_back(static_cast<int>(t), bj.bt_link);
      actuated_index_.push_back(body_offset_[t] + (b.hasFixedBase() ? 0 : 6) + b.getLink(bj.bt_link).m_dofOffset);
    }

  // Cut joints: a Bullet constraint each, and the loop closure over all of them. A cut
  // joint to the world or a welded link gets a fixed, link-less ground body to hold it.
  if (!plan_.cut_joints.empty()) {
    btMultiBody* ground = nullptr;
    auto groundBody = [&]() {
      if (!ground) {
        auto body = std::make_unique<btMultiBody>(0, 1.0, btVector3(1, 1, 1), true, false);
        body->setBaseWorldTransform(btTransform::getIdentity());
        ground = world.addMultiBody(std::move(body));
        world.addIslandCollider(ground, -1);
      }
      return ground;
    };
    std::vector<LoopConstraint> cs;
    for (int k : plan_.cut_joints) {
      const MechanismJoint& j = model_.joints[static_cast<std::size_t>(k)];
      LoopConstraint c;
      c.name = j.name;
      auto side = [&](int link, btMultiBody*& body, int& bt_link, Eigen::Isometry3d& X_MC) {
        if (link == kWorldLink || places_[static_cast<std::size_t>(link)].body < 0) {
          body = groundBody();
          bt_link = -1;
          X_MC = Eigen::Isometry3d::Identity();
          return;
        }
        const LinkPlace& p = places_[static_cast<std::size_t>(link)];
        body = &bodies_[static_cast<std::size_t>(p.body)].bullet();
        bt_link = p.bt_link;
        X_MC = model_.links[static_cast<std::size_t>(link)].X_ML * p.X_CL.inverse();
      };
      Eigen::Isometry3d X_MCa, X_MCb;
      side(j.parent, c.body_a, c.link_a, X_MCa);
      side(j.child, c.body_b, c.link_b, X_MCb);
      c.pivot_a = X_MCa.inverse() * j.origin_M;
      c.pivot_b = X_MCb.inverse() * j.origin_M;
      c.R_ab = X_MCa.linear().transpose() * X_MCb.linear();
      switch (j.type) {
        case MechanismJointType::kBall: c.kind = LoopConstraintKind::kPoint; break;
        case MechanismJointType::kRevolute:
        case MechanismJointType::kContinuous:
          c.kind = LoopConstraintKind::kRevolute;
          c.axis_a = X_MCa.linear().transpose() * j.axis_M;
          c.axis_b = X_MCb.linear().transpose() * j.axis_M;
          break;
        case MechanismJointType::kUniversal:
          c.kind = LoopConstraintKind::kUniversal;
          c.axis_a = X_MCa.linear().transpose() * j.axis_M;
          c.axis_b = X_MCb.linear().transpose() * j.axis2_M;
          break;
        case MechanismJointType::kPrismatic:
          c.kind = LoopConstraintKind::kPrismatic;
          c.axis_a = X_MCa.linear().transpose() * j.axis_M;
          break;
        case MechanismJointType::kFixed: c.kind = LoopConstraintKind::kFixed; break;
      }
      cs.push_back(c);
    }
    for (const LoopConstraint& c : cs) world.addConstraint(std::make_unique<CutJointConstraint>(c));
    loops_ = std::make_shared<LoopClosure>(cs, options_.projection);
    loop_to_mech_.assign(static_cast<std::size_t>(loops_->numVelocities()), -1);
    for (std::size_t b = 0; b < bodies_.size(); ++b) {
      const btMultiBody& bb = bodies_[b].bullet();
      const int first = bb.hasFixedBase() ? 6 : 0;
      for (int d = first; d < 6 + bb.getNumDofs(); ++d) {
        const int li = loops_->stackedIndex(&bb, d);
        if (li >= 0) loop_to_mech_[static_cast<std::size_t>(li)] = body_offset_[b] + d - first;
      }
    }
  }
  assemble(Eigen::VectorXd::Zero(numActuated()));
  if (loops_) {
    dropped_rows_ = loops_->dropRedundantRows(options_.rank_tolerance);
    // The direct solver closes the loops by their rows (the active ones).
    if (world.config().solver == ConstraintSolverType::kDirect) {
      // The velocity projection's metric is the next solve's M: one factorisation serves both.
      LoopProjectionOptions o = loops_->options();
      o.velocity_metric = VelocityMetric::kProjected;
      loops_->setOptions(o);
      world.setDirectSolve([loops = loops_, erp = world.config().erp](double dt) { loops->solveVelocities(dt, erp); });
    }
    // Mobility: the constraints must leave each actuator a motion of its own.
    const Eigen::MatrixXd C = constraintJacobian();
    const auto rank = Eigen::ColPivHouseholderQR<Eigen::MatrixXd>(C).rank();
    const int mobility = n_ - static_cast<int>(rank);
    if (mobility < numActuated()) {
      std::ostringstream os;
      os << model_.source << ": model '" << model_.name << "' is over-constrained: its loops leave " << mobility
         << " degree(s) of freedom for " << numActuated() << " actuated joint(s)";
      throw LoopClosureError(os.str());
    }
  }
}

LoopClosure& Mechanism::loops() {
  if (!loops_) throw std::logic_error("Mechanism '" + model_.name + "' has no loops");
  return *loops_;
}

std::vector<std::string> Mechanism::actuatedNames() const {
  std::vector<std::string> names;
  for (int k : actuated_) names.push_back(model_.joints[static_cast<std::size_t>(k)].name);
  return names;
}

Eigen::VectorXd Mechanism::actuatedPositions() const {
  Eigen::VectorXd q(numActuated());
  for (int i = 0; i < numActuated(); ++i) {
    const auto [b, l] = actuated_dof_[static_cast<std::size_t>(i)];
    q(i) = bodies_[static_cast<std::size_t>(b)].bullet().getJointPos(l);
  }
  return q;
}

Eigen::VectorXd Mechanism::actuatedRates() const {
  Eigen::VectorXd v(numActuated());
  for (int i = 0; i < numActuated(); ++i) {
    const auto [b, l] = actuated_dof_[static_cast<std::size_t>(i)];
    v(i) = bodies_[static_cast<std::size_t>(b)].bullet().getJointVel(l);
  }
  return v;
}

void Mechanism::addActuatorEfforts(const Eigen::VectorXd& tau) {
  if (tau.size() != numActuated())
    throw std::invalid_argument("Mechanism::addActuatorEfforts: expected " + std::to_string(numActuated()) + " efforts");
  for (int i = 0; i < numActuated(); ++i) {
    const auto [b, l] = actuated_dof_[static_cast<std::size_t>(i)];
    bodies_[static_cast<std::size_t>(b)].bullet().addJointTorque(l, tau(i));
  }
}

LoopAssemblyReport Mechanism::assemble(const Eigen::VectorXd& q_actuated) {
  if (q_actuated.size() != numActuated() || !q_actuated.allFinite())
    throw std::invalid_argument("Mechanism::assemble: expected " + std::to_string(numActuated()) + " finite actuated positions");
  // Continuation: the actuated joints move from where they are to the target in steps of
  // at most kStep (rad or m), the loops closed after each, so the assembly stays on the
  // branch (assembly mode) of the current configuration instead of jumping to another.
  constexpr double kStep = 0.05;
  const Eigen::VectorXd q0 = actuatedPositions();
  const double span = (q_actuated - q0).cwiseAbs().maxCoeff();
  const int substeps = std::max(1, static_cast<int>(std::ceil(span / kStep)));
  // On failure the configuration before the call is restored (rates stay zeroed).
  const Configuration saved = configuration();
  LoopAssemblyReport total;
  try {
    for (int s = 1; s <= substeps; ++s) {
      const Eigen::VectorXd q = s == substeps ? q_actuated : Eigen::VectorXd(q0 + (q_actuated - q0) * (double(s) / substeps));
      const LoopAssemblyReport r = assembleAt(q);
      if (s == 1) total.error_before = r.error_before;
      total.error_after = r.error_after;
      total.iterations += r.iterations;
    }
  } catch (const LoopClosureError&) {
    setConfiguration(saved);
    throw;
  }
  return total;
}

Mechanism::Configuration Mechanism::configuration() const {
  Configuration c;
  for (const MultiBody& mb : bodies_) {
    const btMultiBody& b = mb.bullet();
    std::vector<double> q(static_cast<std::size_t>(b.getNumLinks()), 0.0);
    for (int l = 0; l < b.getNumLinks(); ++l)
      if (b.getLink(l).m_dofCount == 1) q[static_cast<std::size_t>(l)] = b.getJointPos(l);
    c.emplace_back(b.getBaseWorldTransform(), std::move(q));
  }
  return c;
}

void Mechanism::setConfiguration(const Configuration& c) {
  for (std::size_t k = 0; k < bodies_.size(); ++k) {
    btMultiBody& b = bodies_[k].bullet();
    b.setBaseWorldTransform(c[k].first);
    for (int l = 0; l < b.getNumLinks(); ++l)
      if (b.getLink(l).m_dofCount == 1) b.setJointPos(l, c[k].second[static_cast<std::size_t>(l)]);
    bodies_[k].refreshWorldTransforms();
  }
}

LoopAssemblyReport Mechanism::assembleAt(const Eigen::VectorXd& q_actuated) {
  for (int i = 0; i < numActuated(); ++i) {
    const auto [b, l] = actuated_dof_[static_cast<std::size_t>(i)];
    bodies_[static_cast<std::size_t>(b)].bullet().setJointPos(l, q_actuated(i));
  }
  for (MultiBody& mb : bodies_) {
    btMultiBody& b = mb.bullet();
    b.setBaseVel(btVector3(0, 0, 0));
    b.setBaseOmega(btVector3(0, 0, 0));
    for (int l = 0; l < b.getNumLinks(); ++l)
      if (b.getLink(l).m_dofCount == 1) b.setJointVel(l, 0.0);
    mb.refreshWorldTransforms();
  }
  if (!loops_) return {};
  std::vector<int> held;
  for (int i : actuated_index_) {
    // mechanism index -> loop-closure index (actuated joints outside every loop need no holding)
    for (std::size_t li = 0; li < loop_to_mech_.size(); ++li)
      if (loop_to_mech_[li] == i) held.push_back(static_cast<int>(li));
  }
  try {
    return loops_->assemble(held, options_.assembly_tolerance, options_.assembly_iterations);
  } catch (const LoopClosureError& e) {
    throw LoopClosureError(model_.source + ": model '" + model_.name + "': " + e.what());
  }
}

Eigen::VectorXd Mechanism::assembleAtTaskPose(const Eigen::VectorXd& x_task) {
  if (!model_.task.present) throw ModelError(model_.source + ": model '" + model_.name + "' names no <fbsim:task_frame>");
  if (!loops_) throw ModelError(model_.source + ": model '" + model_.name + "' has no loops: assembly at a task pose needs them");
  const auto& coords = model_.task.coordinates;
  if (x_task.size() != static_cast<Eigen::Index>(coords.size()) || !x_task.allFinite())
    throw std::invalid_argument("Mechanism::assembleAtTaskPose: expected " + std::to_string(coords.size()) + " finite task coordinates");
  bool full_orientation = true;
  for (int a = 3; a < 6; ++a) full_orientation = full_orientation && std::find(coords.begin(), coords.end(), a) != coords.end();
  // mechanism index -> loop-closure index
  std::vector<int> mech_to_loop(static_cast<std::size_t>(n_), -1);
  for (std::size_t li = 0; li < loop_to_mech_.size(); ++li)
    if (loop_to_mech_[li] >= 0) mech_to_loop[static_cast<std::size_t>(loop_to_mech_[li])] = static_cast<int>(li);

  // Target of each named coordinate as a full pose (unnamed ones from the current pose).
  auto targetPose = [&](const Eigen::VectorXd& x) {
    const Eigen::Isometry3d X = taskFramePose();
    Eigen::Vector3d p = X.translation(), rpy = control::rpyFromRotation(X.linear());
    for (std::size_t i = 0; i < coords.size(); ++i) (coords[i] < 3 ? p(coords[i]) : rpy(coords[i] - 3)) = x(static_cast<Eigen::Index>(i));
    return std::make_pair(p, rpy);
  };
  auto taskResidual = [&](const Eigen::Vector3d& p_des, const Eigen::Vector3d& rpy_des) {
    const Eigen::Isometry3d X = taskFramePose();
    Eigen::VectorXd r(static_cast<Eigen::Index>(coords.size()));
    const Eigen::AngleAxisd err(X.linear() * control::rotationFromRpy(rpy_des).transpose());
    const Eigen::Vector3d rotvec = err.angle() * err.axis();
    const Eigen::Vector3d rpy = control::rpyFromRotation(X.linear());
    for (std::size_t i = 0; i < coords.size(); ++i) {
      const int c = coords[i];
      if (c < 3) {
        r(static_cast<Eigen::Index>(i)) = X.translation()(c) - p_des(c);
      } else if (full_orientation) {
        r(static_cast<Eigen::Index>(i)) = rotvec(c - 3);
      } else {
        r(static_cast<Eigen::Index>(i)) = std::remainder(rpy(c - 3) - rpy_des(c - 3), 2.0 * std::numbers::pi);
      }
    }
    return r;
  };
  const Configuration saved = configuration();  // restored on failure
  assembleAt(actuatedPositions());  // rates to 0, loops closed where they are
  const auto [p0, rpy0] = targetPose(taskCoordinates());
  const auto [p1, rpy1] = targetPose(x_task);
  Eigen::VectorXd d(6);
  d << p1 - p0, Eigen::Vector3d(rpy1 - rpy0).unaryExpr([](double a) { return std::remainder(a, 2.0 * std::numbers::pi); });
  const int substeps = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / 0.02)));
  for (int s = 1; s <= substeps; ++s) {
    const double f = double(s) / substeps;
    const Eigen::Vector3d p_des = p0 + f * d.head<3>();
    const Eigen::Vector3d rpy_des = rpy0 + f * d.tail<3>();
    double err = 0.0;
    int it = 0;
    for (; it < options_.assembly_iterations; ++it) {
      const Eigen::VectorXd phi = loops_->residual();
      const Eigen::VectorXd rt = taskResidual(p_des, rpy_des);
      // The loops by loopClosureError's measure (each cut joint's residual norm), as
      // assemble() judges them: the tolerance bounds what a caller then reads.
      err = std::max(loops_->positionError(), rt.cwiseAbs().maxCoeff());
      if (err <= options_.assembly_tolerance) break;
      Eigen::MatrixXd J(phi.size() + rt.size(), n_);
      const Eigen::MatrixXd Jl = loops_->jacobian();
      J.setZero();
      for (std::size_t c = 0; c < loop_to_mech_.size(); ++c) J.block(0, loop_to_mech_[c], phi.size(), 1) = Jl.col(static_cast<Eigen::Index>(c));
      J.bottomRows(rt.size()) = taskJacobian();
      Eigen::VectorXd r(phi.size() + rt.size());
      r << phi, rt;
      const Eigen::VectorXd dx = -J.completeOrthogonalDecomposition().solve(r);
      Eigen::VectorXd dl = Eigen::VectorXd::Zero(loops_->numVelocities());
      for (int i = 0; i < n_; ++i)
        if (mech_to_loop[static_cast<std::size_t>(i)] >= 0) dl(mech_to_loop[static_cast<std::size_t>(i)]) = dx(i);
      loops_->applyPositionStep(dl);
      if (!std::isfinite(dx.squaredNorm())) break;
    }
    if (!(err <= options_.assembly_tolerance)) {
      setConfiguration(saved);
      std::ostringstream os;
      os << model_.source << ": model '" << model_.name << "': cannot assemble at the task pose (residual " << err
         << " after " << it << " Gauss-Newton iterations at " << int(100.0 * f) << " % of the way; largest allowed "
         << options_.assembly_tolerance << ")";
      throw LoopClosureError(os.str());
    }
  }
  return actuatedPositions();
}

double Mechanism::loopClosureError() const { return loops_ ? loops_->positionError() : 0.0; }

LoopProjectionReport Mechanism::projectLoops(LoopProjection mode) {
  if (!loops_) return {};
  return loops_->project(mode);
}

Eigen::VectorXd Mechanism::velocities() const {
  Eigen::VectorXd v(n_);
  for (std::size_t b = 0; b < bodies_.size(); ++b) {
    const btMultiBody& bb = bodies_[b].bullet();
    const int first = bb.hasFixedBase() ? 6 : 0;
    const btScalar* bv = bb.getVelocityVector();
    for (int d = first; d < 6 + bb.getNumDofs(); ++d) v(body_offset_[b] + d - first) = bv[d];
  }
  return v;
}

Eigen::MatrixXd Mechanism::constraintJacobian() const {
  if (!loops_) return Eigen::MatrixXd::Zero(0, n_);
  const Eigen::MatrixXd Jl = loops_->jacobian();
  const auto& active = loops_->activeRows();
  Eigen::MatrixXd J = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(active.size()), n_);
  for (std::size_t r = 0; r < active.size(); ++r)
    for (std::size_t c = 0; c < loop_to_mech_.size(); ++c) J(static_cast<Eigen::Index>(r), loop_to_mech_[c]) = Jl(active[r], static_cast<Eigen::Index>(c));
  return J;
}

Eigen::Isometry3d Mechanism::linkPose(int link) const {
  const LinkPlace& p = places_.at(static_cast<std::size_t>(link));
  if (p.body < 0) return p.X_CL;  // welded: X_CL holds the world pose
  return bodies_[static_cast<std::size_t>(p.body)].comPose(p.bt_link) * p.X_CL;
}

Eigen::Isometry3d Mechanism::taskFramePose() const {
  if (!model_.task.present) throw ModelError(model_.source + ": model '" + model_.name + "' names no <fbsim:task_frame>");
  return linkPose(model_.task.link) * model_.task.X_LT;
}

Eigen::VectorXd Mechanism::taskCoordinates() const {
  const Eigen::Isometry3d X = taskFramePose();
  const Eigen::Vector3d rpy = control::rpyFromRotation(X.linear());
  const double all[6] = {X.translation().x(), X.translation().y(), X.translation().z(), rpy.x(), rpy.y(), rpy.z()};
  Eigen::VectorXd out(static_cast<Eigen::Index>(model_.task.coordinates.size()));
  for (std::size_t i = 0; i < model_.task.coordinates.size(); ++i) out(static_cast<Eigen::Index>(i)) = all[model_.task.coordinates[i]];
  return out;
}

Eigen::MatrixXd Mechanism::taskJacobian() const {
  const Eigen::Isometry3d X = taskFramePose();
  const LinkPlace& p = places_.at(static_cast<std::size_t>(model_.task.link));
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(model_.task.coordinates.size()), n_);
  if (p.body < 0) return T;
  const btMultiBody& b = bodies_[static_cast<std::size_t>(p.body)].bullet();
  const int first = b.hasFixedBase() ? 6 : 0;
  btAlignedObjectArray<btScalar> sr;
  btAlignedObjectArray<btVector3> sv;
  btAlignedObjectArray<btMatrix3x3> sm;
  std::vector<btScalar> row(static_cast<std::size_t>(6 + b.getNumDofs()));
  for (std::size_t i = 0; i < model_.task.coordinates.size(); ++i) {
    const int c = model_.task.coordinates[i];
    btVector3 n(0, 0, 0);
    n[c % 3] = 1.0;
    std::fill(row.begin(), row.end(), 0.0);
    if (c < 3)
      b.fillConstraintJacobianMultiDof(p.bt_link, toBt(Eigen::Vector3d(X.translation())), btVector3(0, 0, 0), n, row.data(), sr, sv, sm);
    else
      b.fillConstraintJacobianMultiDof(p.bt_link, toBt(Eigen::Vector3d(X.translation())), n, btVector3(0, 0, 0), row.data(), sr, sv, sm);
    for (int d = first; d < 6 + b.getNumDofs(); ++d)
      T(static_cast<Eigen::Index>(i), body_offset_[static_cast<std::size_t>(p.body)] + d - first) = row[static_cast<std::size_t>(d)];
  }
  return T;
}

Eigen::VectorXd Mechanism::taskTwist() const { return taskJacobian() * velocities(); }

MechanismVelocityJacobians Mechanism::velocityJacobians() const {
  const Eigen::MatrixXd C = constraintJacobian();
  const Eigen::MatrixXd T = taskJacobian();
  const int na = numActuated();
  std::vector<int> passive;
  for (int i = 0; i < n_; ++i)
    if (std::find(actuated_index_.begin(), actuated_index_.end(), i) == actuated_index_.end()) passive.push_back(i);
  const auto np = static_cast<Eigen::Index>(passive.size());
  Eigen::MatrixXd Ca(C.rows(), na), Cp(C.rows(), np);
  for (int i = 0; i < na; ++i) Ca.col(i) = C.col(actuated_index_[static_cast<std::size_t>(i)]);
  for (Eigen::Index c = 0; c < np; ++c) Cp.col(c) = C.col(passive[static_cast<std::size_t>(c)]);
  MechanismVelocityJacobians out;
  // Passive rates per actuated rate: Cp vp = -Ca va (least squares; exact away from Type II).
  const Eigen::MatrixXd Vp = Cp.rows() > 0 ? Eigen::MatrixXd(-Cp.completeOrthogonalDecomposition().solve(Ca))
                                           : Eigen::MatrixXd::Zero(np, na);
  out.passive = Eigen::MatrixXd::Zero(n_, na);
  for (int i = 0; i < na; ++i) out.passive(actuated_index_[static_cast<std::size_t>(i)], i) = 1.0;
  for (Eigen::Index c = 0; c < np; ++c) out.passive.row(passive[static_cast<std::size_t>(c)]) = Vp.row(c);
  out.forward = T * out.passive;
  if (out.forward.rows() == out.forward.cols()) {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(out.forward);
    if (lu.isInvertible()) out.inverse = lu.inverse();
  }
  out.type2 = Cp.rows() > 0 ? inverseCondition(Cp) : 1.0;
  Eigen::MatrixXd K(C.rows() + T.rows(), n_);
  K << C, T;
  out.type1 = inverseCondition(K);
  return out;
}

double Mechanism::kineticEnergy() const {
  double T = 0.0;
  std::vector<btVector3> omega, vel;
  for (const MultiBody& mb : bodies_) {
    const btMultiBody& b = mb.bullet();
    omega.assign(static_cast<std::size_t>(b.getNumLinks() + 1), btVector3(0, 0, 0));
    vel.assign(omega.size(), btVector3(0, 0, 0));
    b.compTreeLinkVelocities(omega.data(), vel.data());  // in each link's (COM) frame
    for (int l = -1; l < b.getNumLinks(); ++l) {
      const double m = l < 0 ? b.getBaseMass() : b.getLinkMass(l);
      const btVector3 I = l < 0 ? b.getBaseInertia() : b.getLinkInertia(l);
      if (l < 0 && b.hasFixedBase()) continue;
      const btVector3& w = omega[static_cast<std::size_t>(l + 1)];
      const btVector3& v = vel[static_cast<std::size_t>(l + 1)];
      T += 0.5 * m * v.length2() + 0.5 * (I.x() * w.x() * w.x() + I.y() * w.y() * w.y() + I.z() * w.z() * w.z());
    }
  }
  return T;
}

double Mechanism::potentialEnergy() const {
  double V = 0.0;
  for (const MultiBody& mb : bodies_) {
    const btMultiBody& b = mb.bullet();
    for (int l = -1; l < b.getNumLinks(); ++l) {
      if (l < 0 && b.hasFixedBase()) continue;
      const double m = l < 0 ? b.getBaseMass() : b.getLinkMass(l);
      V -= m * gravity_.dot(mb.comPose(l).translation());
    }
  }
  return V;
}

void Mechanism::appendPlacedVisuals(std::vector<PlacedGeometry>& out) const {
  for (std::size_t i = 0; i < welded_visuals_.size(); ++i)
    out.push_back(PlacedGeometry{&welded_visuals_[i], welded_poses_[i] * welded_visuals_[i].X_LG});
  for (const MultiBody& b : bodies_) b.appendPlacedVisuals(out);
}

Eigen::VectorXd Mechanism::generalizedGravity() const {
  Eigen::VectorXd Q = Eigen::VectorXd::Zero(n_);
  const double g = gravity_.norm();
  if (!(g > 0.0)) return Q;
  const btVector3 n = toBt(Eigen::Vector3d(gravity_ / g));
  btAlignedObjectArray<btScalar> sr;
  btAlignedObjectArray<btVector3> sv;
  btAlignedObjectArray<btMatrix3x3> sm;
  std::vector<btScalar> row;
  for (std::size_t bi = 0; bi < bodies_.size(); ++bi) {
    const MultiBody& mb = bodies_[bi];
    const btMultiBody& b = mb.bullet();
    const int first = b.hasFixedBase() ? 6 : 0;
    row.assign(static_cast<std::size_t>(6 + b.getNumDofs()), 0.0);
    for (int l = -1; l < b.getNumLinks(); ++l) {
      if (l < 0 && b.hasFixedBase()) continue;
      const double m = l < 0 ? b.getBaseMass() : b.getLinkMass(l);
      if (!(m > 0.0)) continue;
      // Row r with r . v = n . (velocity of the COM): the COM Jacobian along gravity.
      std::fill(row.begin(), row.end(), 0.0);
      const Eigen::Vector3d p_com = mb.comPose(l).translation();
      b.fillConstraintJacobianMultiDof(l, toBt(p_com), btVector3(0, 0, 0), n, row.data(), sr, sv, sm);
      for (int d = first; d < 6 + b.getNumDofs(); ++d)
        Q(body_offset_[bi] + d - first) += m * g * row[static_cast<std::size_t>(d)];
    }
  }
  return Q;
}

}  // namespace fbsim::engine
