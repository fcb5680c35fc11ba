#include "control/parsers/stewart_geometry_file.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <numbers>
#include <sstream>
#include <string_view>
#include <system_error>

namespace fbsim::control {
namespace {

using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& field, const std::string& problem) {
  throwStewartGeometryFieldError(source, field, problem);
}

std::string num(double v) { return stewartGeometryNumber(v); }

const json& field(const json& obj, const std::string& source, const std::string& prefix, const char* key) {
  const std::string name = prefix.empty() ? std::string(key) : prefix + "." + key;
  if (!obj.contains(key)) fail(source, name, "missing");
  return obj.at(key);
}

void rejectUnknownKeys(const json& obj, const std::string& source, const std::string& prefix,
                       std::initializer_list<std::string_view> allowed) {
  for (auto it = obj.begin(); it != obj.end(); ++it) {
    bool ok = false;
    for (std::string_view a : allowed) ok = ok || (it.key() == a);
    if (!ok) {
      std::string list;
      for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
      fail(source, prefix.empty() ? it.key() : prefix + "." + it.key(), "unknown field (allowed: " + list + ")");
    }
  }
}

void requireObject(const json& j, const std::string& source, const std::string& name) {
  if (!j.is_object()) fail(source, name, "must be a JSON object");
}

double readNumber(const json& j, const std::string& source, const std::string& name) {
  if (!j.is_number()) fail(source, name, "must be a number");
  const double v = j.get<double>();
  if (!std::isfinite(v)) fail(source, name, "must be finite");
  return v;
}

double readNumberField(const json& obj, const std::string& source, const std::string& prefix, const char* key) {
  return readNumber(field(obj, source, prefix, key), source, prefix.empty() ? key : prefix + "." + key);
}

std::string readStringField(const json& obj, const std::string& source, const char* key) {
  const json& j = field(obj, source, "", key);
  if (!j.is_string()) fail(source, key, "must be a string");
  return j.get<std::string>();
}

Eigen::VectorXd readVector(const json& j, const std::string& source, const std::string& name, int size) {
  if (!j.is_array()) fail(source, name, "must be an array of " + std::to_string(size) + " numbers");
  if (static_cast<int>(j.size()) != size)
    fail(source, name, "must have " + std::to_string(size) + " entries (got " + std::to_string(j.size()) + ")");
  Eigen::VectorXd v(size);
  for (int i = 0; i < size; ++i) v(i) = readNumber(j[static_cast<std::size_t>(i)], source, name + "[" + std::to_string(i) + "]");
  return v;
}

/// Six points either as [[x,y,z] x 6] or as {"radius": r, "angles_deg": [6]} (z = 0).
StewartPoints readPoints(const json& j, const std::string& source, const std::string& name) {
  StewartPoints pts;
  if (j.is_array()) {
    if (j.size() != 6) fail(source, name, "must list 6 points (got " + std::to_string(j.size()) + ")");
    for (int i = 0; i < 6; ++i)
      pts.col(i) = readVector(j[static_cast<std::size_t>(i)], source, name + "[" + std::to_string(i) + "]", 3);
    return pts;
  }
  if (!j.is_object()) fail(source, name, "must be an array of 6 [x, y, z] points or {\"radius\", \"angles_deg\"}");
  rejectUnknownKeys(j, source, name, {"radius", "angles_deg"});
  const double radius = readNumberField(j, source, name, "radius");
  if (!(radius > 0.0)) fail(source, name + ".radius", "must be > 0 (got " + num(radius) + ")");
  const Eigen::VectorXd ang = readVector(field(j, source, name, "angles_deg"), source, name + ".angles_deg", 6);
  for (int i = 0; i < 6; ++i) {
    const double a = ang(i) * std::numbers::pi / 180.0;
    pts.col(i) = Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0.0);
  }
  return pts;
}

void readInertia(const json& obj, const std::string& source, const std::string& prefix, Eigen::Vector3d& out) {
  out = readVector(field(obj, source, prefix, "inertia_principal"), source, prefix + ".inertia_principal", 3);
}

StewartLegPart readLegPart(const json& j, const std::string& source, const std::string& name) {
  requireObject(j, source, name);
  rejectUnknownKeys(j, source, name, {"mass", "inertia_principal", "length", "com_from_joint"});
  StewartLegPart part;
  part.mass = readNumberField(j, source, name, "mass");
  readInertia(j, source, name, part.inertia_principal);
  part.length = readNumberField(j, source, name, "length");
  part.com_from_joint = readNumberField(j, source, name, "com_from_joint");
  return part;
}

}  // namespace

StewartGeometry stewartGeometryFromJson(const json& j, const std::string& source) {
  requireObject(j, source, "<top level>");
  rejectUnknownKeys(j, source, "",
                    {"name", "notes", "base_joints_W", "platform_joints_P", "appendix_3_6", "neutral_height",
                     "platform", "leg_lower", "leg_upper", "leg_length_limits"});
  StewartGeometry g;
  g.name = readStringField(j, source, "name");
  g.notes = readStringField(j, source, "notes");
  if (j.contains("appendix_3_6")) {
    const json& a = j.at("appendix_3_6");
    requireObject(a, source, "appendix_3_6");
    rejectUnknownKeys(a, source, "appendix_3_6", {"a", "b", "d"});
    Lebret36Parameters p;
    p.a = readNumberField(a, source, "appendix_3_6", "a");
    p.b = readNumberField(a, source, "appendix_3_6", "b");
    p.d = readNumberField(a, source, "appendix_3_6", "d");
    if (j.contains("base_joints_W") || j.contains("platform_joints_P"))
      fail(source, "appendix_3_6",
           "the joint points are generated from a, b, d: do not also give base_joints_W / platform_joints_P");
    g.lebret36 = p;
    g.p_WB = lebret36BaseJoints(p);
    g.p_PT = lebret36PlatformJoints(p);
  } else {
    g.p_WB = readPoints(field(j, source, "", "base_joints_W"), source, "base_joints_W");
    g.p_PT = readPoints(field(j, source, "", "platform_joints_P"), source, "platform_joints_P");
  }
  g.neutral_height = readNumberField(j, source, "", "neutral_height");
  const json& pf = field(j, source, "", "platform");
  requireObject(pf, source, "platform");
  rejectUnknownKeys(pf, source, "platform", {"mass", "inertia_principal", "com_P"});
  g.platform_mass = readNumberField(pf, source, "platform", "mass");
  readInertia(pf, source, "platform", g.platform_inertia_principal);
  g.p_PC = readVector(field(pf, source, "platform", "com_P"), source, "platform.com_P", 3);
  g.leg_lower = readLegPart(field(j, source, "", "leg_lower"), source, "leg_lower");
  g.leg_upper = readLegPart(field(j, source, "", "leg_upper"), source, "leg_upper");
  const json& lim = field(j, source, "", "leg_length_limits");
  requireObject(lim, source, "leg_length_limits");
  rejectUnknownKeys(lim, source, "leg_length_limits", {"min", "max"});
  g.leg_length_min = readNumberField(lim, source, "leg_length_limits", "min");
  g.leg_length_max = readNumberField(lim, source, "leg_length_limits", "max");
  validateStewartGeometry(g, source);
  return g;
}

StewartGeometry stewartGeometryFromText(const std::string& text, const std::string& source) {
  const std::string where = "stewart geometry '" + source + "': ";
  // Refuse deep nesting before nlohmann sees it (copies and dumps recurse per level);
  // brackets inside strings do not count.
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kStewartMaxJsonDepth) {
        const auto line = 1 + std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(i), '\n');
        throw StewartGeometryError(where + "line " + std::to_string(line) + ": arrays/objects nested deeper than " +
                                   std::to_string(kStewartMaxJsonDepth) + " levels");
      }
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  json j;
  try {
    j = json::parse(text);
  } catch (const json::out_of_range& e) {
    // nlohmann's "number overflow parsing '1e400'" has no position.
    throw StewartGeometryError(where + "not valid JSON: a number is out of the range of a double: " + e.what());
  } catch (const json::exception& e) {
    throw StewartGeometryError(where + "not valid JSON: " + e.what());
  }
  return stewartGeometryFromJson(j, source);
}

StewartGeometry loadStewartGeometry(const std::string& path) {
  const std::string where = "stewart geometry '" + path + "': ";
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (ec || !std::filesystem::exists(status)) throw StewartGeometryError(where + "cannot open file (no such file)");
  if (std::filesystem::is_directory(status)) throw StewartGeometryError(where + "is a folder, not a geometry file");
  if (!std::filesystem::is_regular_file(status)) throw StewartGeometryError(where + "is not a regular file");
  const auto size = std::filesystem::file_size(path, ec);
  if (!ec && size > kStewartMaxFileBytes)
    throw StewartGeometryError(where + "file is " + std::to_string(size) + " bytes, more than the limit of " +
                               std::to_string(kStewartMaxFileBytes) + " bytes");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw StewartGeometryError(where + "cannot open file");
  // At most one byte beyond the limit (the file may grow after the size check).
  std::string text(static_cast<std::size_t>(std::min<std::uintmax_t>(ec ? kStewartMaxFileBytes : size, kStewartMaxFileBytes)) + 1, '\0');
  try {
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
  } catch (const std::exception& e) {
    throw StewartGeometryError(where + "cannot read file: " + e.what());
  }
  if (in.bad()) throw StewartGeometryError(where + "cannot read file (read error)");
  text.resize(static_cast<std::size_t>(in.gcount()));
  if (text.size() > kStewartMaxFileBytes)
    throw StewartGeometryError(where + "file is more than the limit of " + std::to_string(kStewartMaxFileBytes) + " bytes");
  return stewartGeometryFromText(text, path);
}

std::string stewartPresetPath(const std::string& assets_dir, const std::string& name) {
  if (name.empty() || name.find('/') != std::string::npos || name.find('\\') != std::string::npos ||
      name.find("..") != std::string::npos)
    throw StewartGeometryError("stewart preset name '" + name + "' is invalid (expected a bare name like 'mathworks')");
  const std::filesystem::path p = std::filesystem::path(assets_dir) / "stewart" / (name + ".json");
  if (!std::filesystem::is_regular_file(p))
    throw StewartGeometryError("stewart preset '" + name + "': no file " + p.string());
  return p.string();
}

}  // namespace fbsim::control
