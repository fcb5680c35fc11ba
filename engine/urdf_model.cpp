#include "engine/urdf_model.hpp"

#include "engine/errors.hpp"
#include "control/parsers/xml_scan.hpp"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <initializer_list>
#include <fstream>
#include <functional>
#include <map>
#include <set>
#include <sstream>
#include <system_error>

namespace fbsim::engine {
namespace {

using parsers::scanXml;
using parsers::XmlTag;
using parsers::xmlNestingDepth;

// Collects the messages urdfdom reports through console_bridge while one parse runs,
// so that they can be put into the exception instead of onto stderr. The previous
// handler is restored when the parse ends.
class CapturedLog : public console_bridge::OutputHandler {
 public:
  CapturedLog() { console_bridge::useOutputHandler(this); }
  ~CapturedLog() override { console_bridge::restorePreviousOutputHandler(); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) {
      if (!text_.empty()) text_ += "; ";
      text_ += text;
    }
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_ERROR) {
      if (!errors_.empty()) errors_ += "; ";
      errors_ += text;
    }
  }
  [[nodiscard]] const std::string& text() const { return text_; }
  /// The messages at level ERROR: urdfdom logs a sub-element it could not read (a mass of
  /// "nan", a box size of "inf") at this level and still returns the model, with the link
  /// cut short at that element, so any of these means the file was not read.
  [[nodiscard]] const std::string& errors() const { return errors_; }

 private:
  std::string text_;
  std::string errors_;
};

std::string num(double v) {
  std::ostringstream os;
  os.precision(17);
  os << v;
  return os.str();
}

std::string vec3(double x, double y, double z) { return "(" + num(x) + " " + num(y) + " " + num(z) + ")"; }

void requireFinite(const std::string& where, const std::string& what, std::initializer_list<double> values,
                   const std::string& shown) {
  for (double v : values) {
    if (!std::isfinite(v)) throw ModelError(where + ": " + what + " is not finite (got " + shown + ")");
  }
}

// urdfdom's message for a value it cannot read names the element but not always the text
// ("inertia element ixx is not a valid double"): the numeric attributes whose text is not
// a list of finite numbers, e.g. 'ixx="nan"', for the message (at most three).
std::string unreadableNumbers(const std::string& xml) {
  static const char* const kNumeric[] = {"value", "ixx", "ixy", "ixz", "iyy", "iyz", "izz", "xyz", "rpy", "size",
                                         "radius", "length", "scale", "lower", "upper", "effort", "velocity",
                                         "damping", "friction", "rgba", "multiplier", "offset", "soft_lower_limit",
                                         "soft_upper_limit", "k_position", "k_velocity", "rising", "falling"};
  std::string found;
  int count = 0;
  for (std::size_t at = 0; at < xml.size() && count < 3; ++at) {
    if (at == 0 || !std::isspace(static_cast<unsigned char>(xml[at - 1]))) continue;
    for (const char* name : kNumeric) {
      const std::size_t len = std::char_traits<char>::length(name);
      if (xml.compare(at, len, name) != 0) continue;
      std::size_t k = at + len;
      while (k < xml.size() && std::isspace(static_cast<unsigned char>(xml[k]))) ++k;
      if (k >= xml.size() || xml[k] != '=') continue;
      ++k;
      while (k < xml.size() && std::isspace(static_cast<unsigned char>(xml[k]))) ++k;
      if (k >= xml.size() || (xml[k] != '"' && xml[k] != '\'')) continue;
      const auto end = xml.find(xml[k], k + 1);
      if (end == std::string::npos) continue;
      const std::string text = xml.substr(k + 1, end - k - 1);
      std::istringstream tokens(text);
      bool ok = true;
      for (std::string t; ok && tokens >> t;) {
        double v = 0.0;
        const auto [ptr, ec] = std::from_chars(t.data(), t.data() + t.size(), v);
        ok = ec == std::errc() && ptr == t.data() + t.size() && std::isfinite(v);
      }
      if (!ok) {
        found += (found.empty() ? "" : ", ") + std::string(name) + "=\"" + (text.size() > 40 ? text.substr(0, 40) + "..." : text) + "\"";
        ++count;
      }
      break;
    }
  }
  return found;
}

void checkPose(const urdf::Pose& pose, const std::string& where, const std::string& what) {
  const auto& p = pose.position;
  requireFinite(where, what + " xyz", {p.x, p.y, p.z}, vec3(p.x, p.y, p.z));
  const auto& r = pose.rotation;
  requireFinite(where, what + " rotation", {r.x, r.y, r.z, r.w},
                "quaternion (" + num(r.w) + " " + num(r.x) + " " + num(r.y) + " " + num(r.z) + ")");
  if (!(r.x * r.x + r.y * r.y + r.z * r.z + r.w * r.w > 0.0)) throw ModelError(where + ": " + what + " rotation is zero");
}

Eigen::Isometry3d toIsometry(const urdf::Pose& pose) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.linear() = Eigen::Quaterniond(pose.rotation.w, pose.rotation.x, pose.rotation.y, pose.rotation.z)
                   .normalized()
                   .toRotationMatrix();
  X.translation() = Eigen::Vector3d(pose.position.x, pose.position.y, pose.position.z);
  return X;
}

std::filesystem::path findAssetsDir(const std::filesystem::path& base_dir) {
  for (auto dir = std::filesystem::absolute(base_dir); !dir.empty(); dir = dir.parent_path()) {
    if (dir.filename() == "assets") return dir;
    if (dir == dir.parent_path()) break;
  }
  return {};
}

std::filesystem::path resolveMeshPath(const std::string& filename, const std::filesystem::path& base_dir,
                                      const std::string& where) {
  constexpr std::string_view kPackage = "package://";
  constexpr std::string_view kFile = "file://";
  if (filename.rfind(kFile, 0) == 0) return filename.substr(kFile.size());
  if (filename.rfind(kPackage, 0) == 0) {
    const std::string rest = filename.substr(kPackage.size());
    const auto slash = rest.find('/');
    const auto assets = findAssetsDir(base_dir);
    if (slash == std::string::npos || assets.empty()) {
      throw ModelError(where + ": cannot resolve mesh '" + filename + "' (no assets folder above " +
                       base_dir.string() + ")");
    }
    return assets / rest.substr(slash + 1);
  }
  const std::filesystem::path p(filename);
  return p.is_absolute() ? p : base_dir / p;
}

Geometry toGeometry(const urdf::GeometrySharedPtr& g, const urdf::Pose& origin, const std::filesystem::path& base_dir,
                    const std::string& where, const UrdfParseOptions& options) {
  if (!g) throw ModelError(where + ": element has no <geometry>");
  checkPose(origin, where, "origin");
  Geometry out;
  out.X_LG = toIsometry(origin);
  switch (g->type) {
    case urdf::Geometry::BOX: {
      const auto& b = dynamic_cast<const urdf::Box&>(*g);
      out.shape = Box{Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z)};
      // !(x > 0) also refuses NaN.
      if (!(b.dim.x > 0) || !(b.dim.y > 0) || !(b.dim.z > 0) || !std::isfinite(b.dim.x + b.dim.y + b.dim.z))
        throw ModelError(where + ": box size must be positive and finite (got " + vec3(b.dim.x, b.dim.y, b.dim.z) + ")");
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& c = dynamic_cast<const urdf::Cylinder&>(*g);
      if (!(c.radius > 0) || !(c.length > 0) || !std::isfinite(c.radius + c.length))
        throw ModelError(where + ": cylinder radius and length must be positive and finite (got radius " + num(c.radius) +
                         ", length " + num(c.length) + ")");
      out.shape = Cylinder{c.radius, c.length};
      break;
    }
    case urdf::Geometry::SPHERE: {
      const auto& s = dynamic_cast<const urdf::Sphere&>(*g);
      if (!(s.radius > 0) || !std::isfinite(s.radius))
        throw ModelError(where + ": sphere radius must be positive and finite (got " + num(s.radius) + ")");
      out.shape = Sphere{s.radius};
      break;
    }
    case urdf::Geometry::MESH: {
      const auto& m = dynamic_cast<const urdf::Mesh&>(*g);
      if (!std::isfinite(m.scale.x) || !std::isfinite(m.scale.y) || !std::isfinite(m.scale.z) || m.scale.x == 0 ||
          m.scale.y == 0 || m.scale.z == 0)
        throw ModelError(where + ": mesh scale must be finite and non-zero (got " + vec3(m.scale.x, m.scale.y, m.scale.z) + ")");
      const auto path = resolveMeshPath(m.filename, base_dir, where);
      if (options.require_meshes && !std::filesystem::is_regular_file(path)) {
        throw ModelError(where + ": mesh file '" + m.filename + "' not found (looked for " + path.string() + ")");
      }
      out.shape = Mesh{path.string(), Eigen::Vector3d(m.scale.x, m.scale.y, m.scale.z)};
      break;
    }
    default:
      throw ModelError(where + ": unsupported geometry type");
  }
  return out;
}

UrdfInertial toInertial(const urdf::Inertial& in, const std::string& where) {
  UrdfInertial out;
  out.mass = in.mass;
  checkPose(in.origin, where, "inertial origin");
  out.X_LI = toIsometry(in.origin);
  out.I_I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
  if (!std::isfinite(in.mass) || in.mass <= 0.0) {
    std::ostringstream os;
    os << where << ": mass must be positive and finite (got " << in.mass << " kg)";
    throw ModelError(os.str());
  }
  if (!out.I_I.allFinite()) {
    throw ModelError(where + ": inertia has non-finite entries (ixx " + num(in.ixx) + ", ixy " + num(in.ixy) + ", ixz " +
                     num(in.ixz) + ", iyy " + num(in.iyy) + ", iyz " + num(in.iyz) + ", izz " + num(in.izz) + ")");
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(out.I_I);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  if (!ev.allFinite()) {
    std::ostringstream os;
    os << where << ": inertia tensor is too large to decompose (principal moments " << ev.transpose() << " kg m^2)";
    throw ModelError(os.str());
  }
  if (ev(0) <= 0.0) {
    std::ostringstream os;
    os << where << ": inertia tensor is not positive definite (principal moments " << ev.transpose() << " kg m^2)";
    throw ModelError(os.str());
  }
  // A rigid body's principal moments obey the triangle inequality I_a + I_b >= I_c; allow
  // rounding of a few ulps relative to the largest moment.
  if (ev(0) + ev(1) < ev(2) * (1.0 - 1e-12)) {
    std::ostringstream os;
    os << where << ": inertia violates the triangle inequality (principal moments " << ev.transpose()
       << " kg m^2), no rigid body has it";
    throw ModelError(os.str());
  }
  return out;
}

UrdfModel convert(const urdf::ModelInterface& m, const std::string& source, const std::filesystem::path& base_dir,
                  const UrdfParseOptions& options) {
  UrdfModel out;
  out.name = m.getName();
  out.source = source;
  const urdf::LinkConstSharedPtr root = m.getRoot();
  if (!root) throw ModelError(source + ": model has no root link");

  // Breadth-first from the root so that every parent precedes its children.
  std::vector<urdf::LinkConstSharedPtr> order{root};
  std::vector<urdf::JointConstSharedPtr> joint_of{nullptr};
  // urdfdom accepts a link that is the child of two joints (it keeps the last parent) and
  // then lists it under both: without this check, joints that form a loop never end the walk.
  std::set<std::string> visited{root->name};
  for (std::size_t k = 0; k < order.size(); ++k) {
    for (const auto& j : order[k]->child_joints) {
      const auto child = m.getLink(j->child_link_name);
      if (!child) throw ModelError(source + ": joint '" + j->name + "' names child link '" + j->child_link_name + "' that does not exist");
      if (!visited.insert(child->name).second) {
        throw ModelError(source + ": joint '" + j->name + "' makes link '" + child->name +
                         "' a child a second time (the joints form a loop or give it two parents; a URDF must be a tree)");
      }
      order.push_back(child);
      joint_of.push_back(j);
    }
  }
  if (order.size() != m.links_.size()) {
    throw ModelError(source + ": " + std::to_string(m.links_.size() - order.size()) +
                     " link(s) are not connected to the root link '" + root->name + "'");
  }

  for (std::size_t k = 0; k < order.size(); ++k) {
    const auto& l = *order[k];
    UrdfLink link;
    link.name = l.name;
    const std::string where = source + ": link '" + l.name + "'";
    if (l.inertial) {
      link.inertial = toInertial(*l.inertial, where);
    } else if (!(k == 0 && options.fixed_base)) {
      throw ModelError(where + " has no <inertial> (every moving link needs mass and inertia)");
    }
    for (std::size_t v = 0; v < l.visual_array.size(); ++v) {
      const auto& vis = *l.visual_array[v];
      Geometry g = toGeometry(vis.geometry, vis.origin, base_dir, where + " visual " + std::to_string(v), options);
      g.material = vis.material_name;
      if (vis.material) {
        const auto& c = vis.material->color;
        requireFinite(where + " visual " + std::to_string(v), "material colour", {c.r, c.g, c.b, c.a},
                      "rgba " + num(c.r) + " " + num(c.g) + " " + num(c.b) + " " + num(c.a));
        g.rgba = {c.r, c.g, c.b, c.a};
      }
      link.visuals.push_back(std::move(g));
    }
    for (std::size_t c = 0; c < l.collision_array.size(); ++c) {
      const auto& col = *l.collision_array[c];
      link.collisions.push_back(
          toGeometry(col.geometry, col.origin, base_dir, where + " collision " + std::to_string(c), options));
    }
    out.links.push_back(std::move(link));
  }

  for (std::size_t k = 1; k < order.size(); ++k) {
    const auto& j = *joint_of[k];
    const std::string where = source + ": joint '" + j.name + "'";
    UrdfJoint joint;
    joint.name = j.name;
    joint.child = static_cast<int>(k);
    joint.parent = out.linkIndex(j.parent_link_name);
    checkPose(j.parent_to_joint_origin_transform, where, "origin");
    joint.X_PJ = toIsometry(j.parent_to_joint_origin_transform);
    switch (j.type) {
      case urdf::Joint::REVOLUTE: joint.type = JointType::kRevolute; break;
      case urdf::Joint::CONTINUOUS: joint.type = JointType::kContinuous; break;
      case urdf::Joint::PRISMATIC: joint.type = JointType::kPrismatic; break;
      case urdf::Joint::FIXED: joint.type = JointType::kFixed; break;
      case urdf::Joint::FLOATING: throw ModelError(where + ": joint type 'floating' is not supported inside a tree");
      case urdf::Joint::PLANAR: throw ModelError(where + ": joint type 'planar' is not supported");
      default: throw ModelError(where + ": unknown joint type");
    }
    if (joint.movable()) {
      const Eigen::Vector3d a(j.axis.x, j.axis.y, j.axis.z);
      requireFinite(where, "joint axis", {a.x(), a.y(), a.z()}, vec3(a.x(), a.y(), a.z()));
      if (!(a.norm() > 1e-12)) throw ModelError(where + ": joint axis is zero");
      if (!std::isfinite(a.norm())) throw ModelError(where + ": joint axis is too long to normalise (got " + vec3(a.x(), a.y(), a.z()) + ")");
      joint.axis_J = a.normalized();
    }
    if (j.limits) {
      const auto& l = *j.limits;
      requireFinite(where, "<limit>", {l.lower, l.upper, l.effort, l.velocity},
                    "lower " + num(l.lower) + ", upper " + num(l.upper) + ", effort " + num(l.effort) + ", velocity " +
                        num(l.velocity));
      if ((joint.type == JointType::kRevolute || joint.type == JointType::kPrismatic) && l.lower > l.upper)
        throw ModelError(where + ": <limit> lower " + num(l.lower) + " is above upper " + num(l.upper));
      if (l.effort < 0 || l.velocity < 0)
        throw ModelError(where + ": <limit> effort and velocity must not be negative (got effort " + num(l.effort) +
                         ", velocity " + num(l.velocity) + ")");
      joint.lower = l.lower;
      joint.upper = l.upper;
      joint.effort = l.effort;
      joint.velocity = l.velocity;
    }
    if (j.dynamics) {
      requireFinite(where, "<dynamics>", {j.dynamics->damping, j.dynamics->friction},
                    "damping " + num(j.dynamics->damping) + ", friction " + num(j.dynamics->friction));
      joint.damping = j.dynamics->damping;
      joint.friction = j.dynamics->friction;
    }
    out.joints.push_back(std::move(joint));
  }
  return out;
}

}  // namespace

int UrdfModel::linkIndex(const std::string& link_name) const {
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (links[i].name == link_name) return static_cast<int>(i);
  }
  throw ModelError(source + ": no link named '" + link_name + "'");
}

int UrdfModel::jointIndex(const std::string& joint_name) const {
  for (std::size_t i = 0; i < joints.size(); ++i) {
    if (joints[i].name == joint_name) return static_cast<int>(i);
  }
  throw ModelError(source + ": no joint named '" + joint_name + "'");
}

std::vector<std::string> UrdfModel::movableJointNames() const {
  std::vector<std::string> names;
  for (const auto& j : joints) {
    if (j.movable()) names.push_back(j.name);
  }
  return names;
}

namespace {

// The value of attribute `name` in a start tag's attribute text ("" when absent).
std::string_view attributeValue(std::string_view attributes, std::string_view name) {
  std::size_t i = 0;
  const std::size_t n = attributes.size();
  while (i < n) {
    while (i < n && (std::isspace(static_cast<unsigned char>(attributes[i])) || attributes[i] == '/')) ++i;
    const std::size_t key_begin = i;
    while (i < n && attributes[i] != '=' && !std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
    const std::string_view key = attributes.substr(key_begin, i - key_begin);
    while (i < n && std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
    if (i >= n || attributes[i] != '=') return {};
    ++i;
    while (i < n && std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
    if (i >= n) return {};
    std::string_view value;
    if (attributes[i] == '"' || attributes[i] == '\'') {
      const auto close = attributes.find(attributes[i], i + 1);
      if (close == std::string_view::npos) return {};
      value = attributes.substr(i + 1, close - i - 1);
      i = close + 1;
    } else {
      const std::size_t v = i;
      while (i < n && !std::isspace(static_cast<unsigned char>(attributes[i]))) ++i;
      value = attributes.substr(v, i - v);
    }
    if (key == name) return value;
  }
  return {};
}

// urdfdom links a child link to its parent by shared_ptr when it builds the tree; if the
// joints form a loop and urdfdom then refuses the model (no root link), it drops the model
// with the loop inside: a leak that no caller can reach. So a loop is found here, in the
// text, before urdfdom sees it: the first <parent link> and <child link> of every <joint>
// directly inside the first <robot>. Returns a message naming a link on the loop, or "".
std::string findJointLoop(std::string_view xml) {
  std::map<std::string, std::vector<std::string>, std::less<>> children;  // parent -> children
  std::set<std::string, std::less<>> joint_names;
  bool in_robot = false, robot_seen = false, duplicate = false;
  std::string joint_name, parent, child;
  bool in_joint = false;
  scanXml(xml, [&](const XmlTag& tag) {
    if (tag.depth == 1) {
      if (!tag.end && tag.name == "robot" && !robot_seen) {
        robot_seen = true;
        in_robot = !tag.empty;
      } else if (tag.end && in_robot) {
        in_robot = false;
        return false;  // the first robot is done
      }
    } else if (in_robot && tag.depth == 2 && tag.name == "joint") {
      if (!tag.end) {
        joint_name = std::string(attributeValue(tag.attributes, "name"));
        parent.clear();
        child.clear();
        in_joint = !tag.empty;
        duplicate = duplicate || !joint_names.insert(joint_name).second;
      }
      if (tag.end || tag.empty) {
        in_joint = false;
        if (!parent.empty() && !child.empty()) children[parent].push_back(child);
      }
    } else if (in_joint && tag.depth == 3 && !tag.end) {
      if (tag.name == "parent" && parent.empty()) parent = std::string(attributeValue(tag.attributes, "link"));
      if (tag.name == "child" && child.empty()) child = std::string(attributeValue(tag.attributes, "link"));
    }
    return true;
  });
  if (duplicate) return {};  // urdfdom refuses a repeated joint name before it links anything
  // Depth-first search for a cycle, iteratively (0 = new, 1 = on the path, 2 = done).
  std::map<std::string_view, int> state;
  for (const auto& [start, unused] : children) {
    if (state[start] != 0) continue;
    std::vector<std::pair<std::string_view, std::size_t>> path{{start, 0}};
    state[start] = 1;
    while (!path.empty()) {
      auto& [node, next] = path.back();
      const auto it = children.find(node);
      if (it == children.end() || next >= it->second.size()) {
        state[node] = 2;
        path.pop_back();
        continue;
      }
      const std::string_view c = it->second[next++];
      if (state[c] == 1) return std::string(c);
      if (state[c] == 0) {
        state[c] = 1;
        path.emplace_back(c, 0);
      }
    }
  }
  return {};
}

// Byte offset of the first byte that is not part of valid UTF-8 (RFC 3629: no overlong
// forms, no surrogates, at most U+10FFFF) or is NUL; npos when the text is clean.
std::size_t firstBadByte(std::string_view text) {
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  for (std::size_t i = 0; i < n;) {
    const unsigned c = p[i];
    if (c == 0) return i;
    if (c < 0x80) {
      ++i;
      continue;
    }
    std::size_t len = 0;
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the second byte
    if (c >= 0xC2 && c <= 0xDF) {
      len = 2;
    } else if (c >= 0xE0 && c <= 0xEF) {
      len = 3;
      if (c == 0xE0) lo = 0xA0;
      if (c == 0xED) hi = 0x9F;
    } else if (c >= 0xF0 && c <= 0xF4) {
      len = 4;
      if (c == 0xF0) lo = 0x90;
      if (c == 0xF4) hi = 0x8F;
    } else {
      return i;
    }
    if (i + len > n) return i;
    if (p[i + 1] < lo || p[i + 1] > hi) return i;
    for (std::size_t k = 2; k < len; ++k)
      if (p[i + k] < 0x80 || p[i + k] > 0xBF) return i;
    i += len;
  }
  return std::string_view::npos;
}

}  // namespace

UrdfModel parseUrdfString(const std::string& xml, const std::string& source, const std::filesystem::path& base_dir,
                          const UrdfParseOptions& options) {
  if (xml.size() > kMaxUrdfBytes) {
    throw ModelError(source + ": URDF is " + std::to_string(xml.size()) + " bytes, more than the limit of " +
                     std::to_string(kMaxUrdfBytes) + " bytes");
  }
  // TinyXML steps over a multi-byte UTF-8 character by the length its first byte announces,
  // past the end of the text when the character is cut off there (a heap read overflow,
  // found by fuzz_urdf); a NUL byte would hide the rest of the text from it.
  if (const std::size_t bad = firstBadByte(xml); bad != std::string_view::npos) {
    throw ModelError(source + ": invalid URDF: " +
                     (xml[bad] == '\0' ? std::string("a NUL byte") : std::string("text that is not valid UTF-8")) +
                     " at byte " + std::to_string(bad) + " (a URDF must be UTF-8 text)");
  }
  // TinyXML parses and frees elements recursively: 100k nested elements overflow the stack.
  if (const int depth = xmlNestingDepth(xml, kMaxUrdfXmlDepth); depth > kMaxUrdfXmlDepth) {
    throw ModelError(source + ": invalid URDF: XML elements nested deeper than " + std::to_string(kMaxUrdfXmlDepth) +
                     " levels (a URDF needs about 5)");
  }
  if (const std::string link = findJointLoop(xml); !link.empty()) {
    throw ModelError(source + ": the joints form a loop through link '" + link +
                     "' (a link is its own ancestor; a URDF must be a tree)");
  }
  urdf::ModelInterfaceSharedPtr model;
  std::string log, errors;
  {
    CapturedLog capture;
    try {
      model = urdf::parseURDF(xml);
    } catch (const std::exception& e) {
      throw ModelError(source + ": " + e.what());
    }
    log = capture.text();
    errors = capture.errors();
  }
  if (!model) {
    const std::string numbers = unreadableNumbers(xml);
    throw ModelError(source + ": invalid URDF: " + (log.empty() ? std::string("parser rejected it") : log) +
                     (numbers.empty() ? "" : " (not finite numbers: " + numbers + ")"));
  }
  // urdfdom links hold their children by shared_ptr; a malformed model whose joints form
  // a loop is a reference cycle that would never be freed. Cut the links' child lists
  // once the conversion is done, on success or on error.
  struct CutChildLinks {
    urdf::ModelInterface& m;
    ~CutChildLinks() {
      for (auto& [name, link] : m.links_) {
        link->child_links.clear();
        link->child_joints.clear();
      }
    }
  } cut{*model};
  // urdfdom kept a link it could not read to the end (see CapturedLog::errors).
  if (!errors.empty()) {
    const std::string numbers = unreadableNumbers(xml);
    throw ModelError(source + ": invalid URDF: " + errors + (numbers.empty() ? "" : " (not finite numbers: " + numbers + ")"));
  }
  return convert(*model, source, base_dir, options);
}

UrdfModel parseUrdfFile(const std::filesystem::path& path, const UrdfParseOptions& options) {
  const std::string name = path.string();
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw ModelError(name + ": cannot open URDF file (no such file)");
  if (std::filesystem::is_directory(status)) throw ModelError(name + ": is a folder, not a URDF file");
  if (!std::filesystem::is_regular_file(status)) throw ModelError(name + ": is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kMaxUrdfBytes) {
    throw ModelError(name + ": URDF file is " + std::to_string(size) + " bytes, more than the limit of " +
                     std::to_string(kMaxUrdfBytes) + " bytes");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ModelError(name + ": cannot open URDF file");
  // At most one byte beyond the limit (the file may grow after the size check).
  std::string text(static_cast<std::size_t>(std::min<std::uintmax_t>(ec ? kMaxUrdfBytes : size, kMaxUrdfBytes)) + 1, '\0');
  try {
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
  } catch (const std::exception& e) {
    throw ModelError(name + ": cannot read URDF file: " + e.what());
  }
  if (in.bad()) throw ModelError(name + ": cannot read URDF file (read error)");
  text.resize(static_cast<std::size_t>(in.gcount()));
  return parseUrdfString(text, name, path.parent_path(), options);
}

}  // namespace fbsim::engine
