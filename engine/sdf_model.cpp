#include "engine/sdf_model.hpp"

#include "engine/errors.hpp"

#include "control/model/orientation.hpp"

#include <sdf/sdf.hh>

#include <cmath>
#include <fstream>
#include <sstream>

namespace fbsim::engine {
namespace {

using ignition::math::Pose3d;
using ignition::math::Vector3d;

Eigen::Vector3d toEigen(const Vector3d& v) { return {v.X(), v.Y(), v.Z()}; }

Eigen::Isometry3d toEigen(const Pose3d& p) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = toEigen(p.Pos());
  const auto& q = p.Rot();
  X.linear() = Eigen::Quaterniond(q.W(), q.X(), q.Y(), q.Z()).normalized().toRotationMatrix();
  return X;
}

// "x y z roll pitch yaw" -> pose (SDFormat's convention R = Rz(yaw) Ry(pitch) Rx(roll)).
Eigen::Isometry3d poseFromText(const std::string& text, const std::string& where) {
  std::istringstream in(text);
  double v[6];
  for (double& x : v)
    if (!(in >> x) || !std::isfinite(x)) throw ModelError(where + ": expected six finite numbers 'x y z roll pitch yaw', got '" + text + "'");
  std::string rest;
  if (in >> rest) throw ModelError(where + ": expected six numbers 'x y z roll pitch yaw', got '" + text + "'");
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(v[0], v[1], v[2]);
  X.linear() = control::rotationFromRpy(Eigen::Vector3d(v[3], v[4], v[5]));
  return X;
}

std::string errorsText(const sdf::Errors& errors) {
  std::string s;
  for (const auto& e : errors) {
    if (!s.empty()) s += "; ";
    s += e.Message();
  }
  return s;
}

// Text of a custom element (libsdformat keeps them as elements without a description).
std::string elementText(const sdf::ElementPtr& e) {
  if (!e) return {};
  const sdf::ParamPtr value = e->GetValue();
  std::string s = value ? value->GetAsString() : std::string();
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return {};
  return s.substr(first, s.find_last_not_of(" \t\r\n") - first + 1);
}

bool flagValue(const sdf::ElementPtr& e, const std::string& where) {
  const std::string t = elementText(e);
  if (t.empty() || t == "true" || t == "1") return true;
  if (t == "false" || t == "0") return false;
  throw ModelError(where + ": expected true or false, got '" + t + "'");
}

// Every fbsim: child of `parent` must be one of `known`.
void checkExtensions(const sdf::ElementPtr& parent, const std::vector<std::string>& known, const std::string& where) {
  for (sdf::ElementPtr c = parent->GetFirstElement(); c; c = c->GetNextElement()) {
    const std::string& name = c->GetName();
    if (name.rfind("fbsim:", 0) != 0) continue;
    bool ok = false;
    for (const auto& k : known) ok = ok || k == name;
    if (!ok) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      throw ModelError(where + ": unknown extension element <" + name + "> (known here: " + (list.empty() ? "none" : list) + ")");
    }
  }
}

MechanismJointType jointType(const sdf::Joint& j, const std::string& where) {
  switch (j.Type()) {
    case sdf::JointType::FIXED: return MechanismJointType::kFixed;
    case sdf::JointType::REVOLUTE: return MechanismJointType::kRevolute;
    case sdf::JointType::CONTINUOUS: return MechanismJointType::kContinuous;
    case sdf::JointType::PRISMATIC: return MechanismJointType::kPrismatic;
    case sdf::JointType::UNIVERSAL: return MechanismJointType::kUniversal;
    case sdf::JointType::BALL: return MechanismJointType::kBall;
    default: break;
  }
  throw ModelError(where + ": joint type not supported (fixed, revolute, continuous, prismatic, universal, ball)");
}

Geometry visualGeometry(const sdf::Visual& v, const Eigen::Isometry3d& X_LG, const std::string& where,
                        const std::filesystem::path& base_dir) {
  Geometry g;
  g.X_LG = X_LG;
  const sdf::Geometry* geom = v.Geom();
  if (!geom) throw ModelError(where + ": visual '" + v.Name() + "' has no geometry");
  switch (geom->Type()) {
    case sdf::GeometryType::BOX: g.shape = Box{toEigen(geom->BoxShape()->Size())}; break;
    case sdf::GeometryType::CYLINDER:
      g.shape = Cylinder{geom->CylinderShape()->Radius(), geom->CylinderShape()->Length()};
      break;
    case sdf::GeometryType::SPHERE: g.shape = Sphere{geom->SphereShape()->Radius()}; break;
    case sdf::GeometryType::MESH: {
      std::filesystem::path p = geom->MeshShape()->Uri();
      if (p.string().rfind("file://", 0) == 0) p = p.string().substr(7);
      if (p.is_relative()) p = base_dir / p;
      if (!std::filesystem::exists(p)) throw ModelError(where + ": visual '" + v.Name() + "': mesh file '" + p.string() + "' does not exist");
      g.shape = Mesh{p.string(), toEigen(geom->MeshShape()->Scale())};
      break;
    }
    default: throw ModelError(where + ": visual '" + v.Name() + "': geometry type not supported (box, cylinder, sphere, mesh)");
  }
  if (const sdf::Material* mat = v.Material()) {
    const auto c = mat->Diffuse();
    g.rgba = {c.R(), c.G(), c.B(), c.A()};
  }
  return g;
}

MechanismModel convert(const sdf::Root& root, const std::string& source, const std::filesystem::path& base_dir) {
  const sdf::Model* model = root.Model();
  if (!model) throw ModelError(source + ": no <model> in the file");
  if (model->ModelCount() > 0) throw ModelError(source + ": model '" + model->Name() + "': nested models are not supported");
  MechanismModel m;
  m.name = model->Name();
  m.source = source;
  const std::string prefix = source + ": model '" + m.name + "'";
  checkExtensions(model->Element(), {"fbsim:task_frame"}, prefix);
  for (uint64_t i = 0; i < model->LinkCount(); ++i) {
    const sdf::Link* l = model->LinkByIndex(i);
    const std::string where = prefix + ": link '" + l->Name() + "'";
    checkExtensions(l->Element(), {}, where);
    MechanismLink link;
    link.name = l->Name();
    Pose3d X;
    const sdf::Errors e = l->SemanticPose().Resolve(X, "__model__");
    if (!e.empty()) throw ModelError(where + ": pose: " + errorsText(e));
    link.X_ML = toEigen(X);
    if (!l->Element()->HasElement("inertial")) throw ModelError(where + ": has no <inertial> (a mass and inertia are required)");
    const auto& inertial = l->Inertial();
    link.mass = inertial.MassMatrix().Mass();
    link.X_LI = toEigen(inertial.Pose());
    const auto moi = inertial.MassMatrix().Moi();
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) link.I_I(r, c) = moi(static_cast<std::size_t>(r), static_cast<std::size_t>(c));
    for (uint64_t v = 0; v < l->VisualCount(); ++v) {
      const sdf::Visual* vis = l->VisualByIndex(v);
      Pose3d Xv;
      const sdf::Errors ev = vis->SemanticPose().Resolve(Xv, "__model__");
      if (!ev.empty()) throw ModelError(where + ": visual '" + vis->Name() + "': pose: " + errorsText(ev));
      link.visuals.push_back(visualGeometry(*vis, link.X_ML.inverse() * toEigen(Xv), where, base_dir));
    }
    m.links.push_back(std::move(link));
  }
  for (uint64_t i = 0; i < model->JointCount(); ++i) {
    const sdf::Joint* j = model->JointByIndex(i);
    const std::string where = prefix + ": joint '" + j->Name() + "'";
    checkExtensions(j->Element(), {"fbsim:actuated", "fbsim:cut"}, where);
    MechanismJoint joint;
    joint.name = j->Name();
    joint.type = jointType(*j, where);
    auto link = [&](const std::string& name, const char* role) {
      if (name == "world") return kWorldLink;
      const int k = m.linkIndex(name);
      if (k < 0) throw ModelError(where + ": " + role + " '" + name + "' is not a link of the model");
      return k;
    };
    joint.parent = link(j->ParentLinkName(), "parent");
    joint.child = link(j->ChildLinkName(), "child");
    Pose3d X;
    const sdf::Errors e = j->SemanticPose().Resolve(X, "__model__");
    if (!e.empty()) throw ModelError(where + ": pose: " + errorsText(e));
    joint.origin_M = toEigen(X.Pos());
    for (unsigned a = 0; a < 2; ++a) {
      const sdf::JointAxis* axis = j->Axis(a);
      if (!axis) continue;
      Vector3d xyz;
      const sdf::Errors ea = axis->ResolveXyz(xyz, "__model__");
      if (!ea.empty()) throw ModelError(where + ": axis: " + errorsText(ea));
      (a == 0 ? joint.axis_M : joint.axis2_M) = toEigen(xyz).normalized();
      if (a == 0) {
        joint.lower = axis->Lower();
        joint.upper = axis->Upper();
      }
    }
    const sdf::ElementPtr el = j->Element();
    if (el->HasElement("fbsim:actuated")) joint.actuated = flagValue(el->GetElement("fbsim:actuated"), where + ": <fbsim:actuated>");
    if (el->HasElement("fbsim:cut")) joint.cut = flagValue(el->GetElement("fbsim:cut"), where + ": <fbsim:cut>");
    m.joints.push_back(joint);
  }
  const sdf::ElementPtr mel = model->Element();
  if (mel->HasElement("fbsim:task_frame")) {
    const sdf::ElementPtr t = mel->GetElement("fbsim:task_frame");
    const std::string where = prefix + ": <fbsim:task_frame>";
    checkExtensions(t, {"fbsim:pose", "fbsim:coordinates"}, where);
    const sdf::ParamPtr link_attr = t->GetAttribute("link");
    const std::string link_name = link_attr ? link_attr->GetAsString() : std::string();
    m.task.present = true;
    m.task.link = m.linkIndex(link_name);
    if (m.task.link < 0) throw ModelError(where + ": link '" + link_name + "' is not a link of the model");
    if (t->HasElement("fbsim:pose")) m.task.X_LT = poseFromText(elementText(t->GetElement("fbsim:pose")), where + ": <fbsim:pose>");
    std::istringstream in(t->HasElement("fbsim:coordinates") ? elementText(t->GetElement("fbsim:coordinates")) : std::string());
    static const char* const kNames[6] = {"x", "y", "z", "roll", "pitch", "yaw"};
    std::string word;
    int last = -1;
    while (in >> word) {
      int k = -1;
      for (int c = 0; c < 6; ++c)
        if (word == kNames[c]) k = c;
      if (k < 0) throw ModelError(where + ": unknown coordinate '" + word + "' (x y z roll pitch yaw)");
      if (k <= last) throw ModelError(where + ": coordinates must be distinct and in the order x y z roll pitch yaw");
      last = k;
      m.task.coordinates.push_back(k);
    }
    if (m.task.coordinates.empty()) throw ModelError(where + ": <fbsim:coordinates> names no coordinate");
  }
  validateMechanism(m);
  return m;
}

MechanismModel parse(const std::string& xml, const std::string& source, const std::filesystem::path& base_dir) {
  if (xml.size() > kMaxSdfBytes)
    throw ModelError(source + ": SDF text is larger than the limit of " + std::to_string(kMaxSdfBytes) + " bytes");
  // libsdformat also prints its errors on the console; they are reported here instead.
  sdf::Console::Instance()->SetQuiet(true);
  sdf::Root root;
  const sdf::Errors errors = root.LoadSdfString(xml);
  if (!errors.empty()) throw ModelError(source + ": " + errorsText(errors));
  return convert(root, source, base_dir);
}

}  // namespace

MechanismModel parseSdfString(const std::string& xml, const std::string& source) {
  return parse(xml, source, std::filesystem::current_path());
}

MechanismModel parseSdfFile(const std::filesystem::path& path) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ModelError(name + ": cannot open SDF file (no such file)");
  if (!std::filesystem::is_regular_file(status)) throw ModelError(name + ": is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxSdfBytes)
    throw ModelError(name + ": SDF file is " + std::to_string(size) + " bytes, more than the limit of " +
                     std::to_string(kMaxSdfBytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(name + ": cannot open SDF file");
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ModelError(name + ": cannot read SDF file (read error)");
  return parse(text.str(), name, path.parent_path());
}

}  // namespace fbsim::engine
