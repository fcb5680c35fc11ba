// stewart_jacobian: leg lengths, leg-rate Jacobian J_L = dL/dq and its condition number for
// a Stewart platform preset (or geometry file) at a pose, printed as JSON on stdout.
// With --line-to, also scans the straight line from --pose to that pose: condition number
// range, leg length range and the points where det(J_L) changes sign (singularities).
//
//   stewart_jacobian [--preset mathworks | --geometry FILE] [--pose X Y Z beta gamma delta]
//                    [--line-to X Y Z beta gamma delta [--samples N]]
// Pose: Z is the offset from the neutral height, angles in rad, R = Ry(gamma) Rx(beta) Rz(delta).
// Exit status as in every binary (scenarios/common/cli.hpp): 0, 1 bad input (message
// naming it), 2 command-line usage error; no files are written.
#include "control/model/stewart_geometry.hpp"
#include "control/parsers/stewart_geometry_file.hpp"
#include "control/model/stewart_kinematics.hpp"
#include "scenarios/common/cli.hpp"

#include <CLI/CLI.hpp>
#include <Eigen/LU>
#include <Eigen/SVD>
#include <nlohmann/json.hpp>

#include <cmath>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fc = fbsim::control;
using nlohmann::json;

namespace {

fc::StewartVector6 toPose(const std::vector<double>& v, const char* option) {
  if (v.size() != 6)
    throw std::invalid_argument(std::string(option) + " needs 6 values X Y Z beta gamma delta (got " +
                                std::to_string(v.size()) + ")");
  fc::StewartVector6 q;
  for (int i = 0; i < 6; ++i) {
    if (!std::isfinite(v[static_cast<std::size_t>(i)]))
      throw std::invalid_argument(std::string(option) + " value " + std::to_string(i + 1) + " is not finite");
    q(i) = v[static_cast<std::size_t>(i)];
  }
  return q;
}

json toJson(const fc::StewartVector6& v) {
  json a = json::array();
  for (int i = 0; i < 6; ++i) a.push_back(v(i));
  return a;
}

json toJson(const fc::StewartMatrix6& M) {
  json rows = json::array();
  for (int i = 0; i < 6; ++i) rows.push_back(toJson(fc::StewartVector6(M.row(i).transpose())));
  return rows;
}

double minSingularValue(const fc::StewartMatrix6& J) { return Eigen::JacobiSVD<fc::StewartMatrix6>(J).singularValues()(5); }

// Scan q(t) = q0 + t (q1 - q0), t in [0, 1], at `samples` + 1 points; locate det(J_L) = 0
// crossings by bisection.
json scanLine(const fc::StewartGeometry& g, const fc::StewartVector6& q0, const fc::StewartVector6& q1, int samples) {
  auto at = [&](double t) { return fc::StewartVector6(q0 + t * (q1 - q0)); };
  auto det = [&](double t) { return fc::stewartLegJacobian(g, at(t)).determinant(); };
  double cmin = std::numeric_limits<double>::infinity(), cmax = 0.0, tmin = 0.0, tmax = 0.0;
  fc::StewartVector6 Lmin = fc::StewartVector6::Constant(std::numeric_limits<double>::infinity()), Lmax = fc::StewartVector6::Zero();
  json crossings = json::array();
  bool outside_limits = false;
  double d_prev = 0.0;
  for (int k = 0; k <= samples; ++k) {
    const double t = static_cast<double>(k) / samples;
    fc::StewartKinematicsData d;
    fc::computeStewartLegJacobian(g, at(t), d);
    const double c = fc::stewartConditionNumber(d.J_L_q);
    if (c < cmin) { cmin = c; tmin = t; }
    if (c > cmax) { cmax = c; tmax = t; }
    Lmin = Lmin.cwiseMin(d.L);
    Lmax = Lmax.cwiseMax(d.L);
    outside_limits = outside_limits || d.L.minCoeff() < g.leg_length_min || d.L.maxCoeff() > g.leg_length_max;
    const double dk = d.J_L_q.determinant();
    if (k > 0 && ((dk < 0) != (d_prev < 0))) {
      double lo = static_cast<double>(k - 1) / samples, hi = t, dlo = d_prev;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi), dm = det(mid);
        if ((dm < 0) == (dlo < 0)) { lo = mid; dlo = dm; } else { hi = mid; }
      }
      const double ts = 0.5 * (lo + hi);
      crossings.push_back({{"t", ts},
                           {"pose", toJson(at(ts))},
                           {"min_singular_value", minSingularValue(fc::stewartLegJacobian(g, at(ts)))}});
    }
    d_prev = dk;
  }
  return {{"from", toJson(q0)},
          {"to", toJson(q1)},
          {"samples", samples},
          {"condition_number_min", cmin},
          {"t_at_condition_number_min", tmin},
          {"condition_number_max", cmax},
          {"t_at_condition_number_max", tmax},
          {"determinant_sign_changes", crossings},
          {"leg_length_min", toJson(Lmin)},
          {"leg_length_max", toJson(Lmax)},
          {"leaves_leg_length_limits", outside_limits}};
}

// The first number in `j` that is not finite (nlohmann would print it as null): its JSON
// path ("condition_number", "leg_lengths[0]", "line.condition_number_max") and value.
std::optional<std::pair<std::string, double>> firstNonFinite(const json& j, const std::string& path = "") {
  if (j.is_number_float() && !std::isfinite(j.get<double>())) return std::make_pair(path, j.get<double>());
  if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      if (auto bad = firstNonFinite(j[i], path + "[" + std::to_string(i) + "]")) return bad;
  } else if (j.is_object()) {
    for (const auto& [key, value] : j.items())
      if (auto bad = firstNonFinite(value, path.empty() ? key : path + "." + key)) return bad;
  }
  return std::nullopt;
}

// Refuses a result that holds a non-finite number: which one, its value, and why.
void requireFiniteResult(const json& out) {
  const auto bad = firstNonFinite(out);
  if (!bad) return;
  std::ostringstream os;
  os << "result '" << bad->first << "' is not finite (" << bad->second << "): ";
  if (!firstNonFinite(out["leg_lengths"]) && !firstNonFinite(out["jacobian"]))
    os << "J_L is singular at this pose or along the line (its smallest singular value is 0, so its condition number "
          "is infinite); choose a pose away from the singularity";
  else
    os << "the pose is beyond the range in which the leg lengths and J_L can be computed in double precision; give "
          "a pose of the platform's size (metres and radians)";
  throw std::invalid_argument(os.str());
}

}  // namespace

int main(int argc, char** argv) {
  return fbsim::scenario::guardedMain("stewart_jacobian", [&]() -> int {
    CLI::App app{"Stewart platform leg lengths, leg-rate Jacobian J_L = dL/dq and cond(J_L) as JSON"};
    std::string preset = "mathworks";
    std::string geometry_file;
    std::string assets_dir = FBSIM_ASSETS_DIR;
    std::vector<double> pose{0, 0, 0, 0, 0, 0};
    std::vector<double> line_to;
    int samples = 1000;
    auto* preset_opt = app.add_option("--preset", preset, "geometry preset in <assets>/stewart/ (mathworks, lebret36)");
    app.add_option("--geometry", geometry_file, "geometry JSON file (instead of --preset)")->excludes(preset_opt);
    app.add_option("--assets", assets_dir, "assets directory holding stewart/<preset>.json");
    app.add_option("--pose", pose, "X Y Z beta gamma delta [m, m, m (offset from neutral height), rad, rad, rad]")
        ->expected(6);
    app.add_option("--line-to", line_to, "also scan the straight line from --pose to this pose")->expected(6);
    app.add_option("--samples", samples, "samples along --line-to")->check(CLI::Range(1, 10000000));
    if (const auto rc = fbsim::scenario::parseCommandLine(app, argc, argv)) return *rc;

    const fc::StewartVector6 q = toPose(pose, "--pose");
    const std::string path = geometry_file.empty() ? fc::stewartPresetPath(assets_dir, preset) : geometry_file;
    const fc::StewartGeometry g = fc::loadStewartGeometry(path);
    fc::StewartKinematicsData d;
    fc::computeStewartLegJacobian(g, q, d);
    json out;
    out["geometry"] = g.name;
    out["geometry_file"] = path;
    out["pose"] = toJson(q);
    out["pose_convention"] =
        "q = [X, Y, Z, beta, gamma, delta]; platform centre [X, Y, neutral_height + Z]; R = Ry(gamma) Rx(beta) Rz(delta)";
    out["neutral_height"] = g.neutral_height;
    out["leg_lengths"] = toJson(d.L);
    out["jacobian"] = toJson(d.J_L_q);
    out["jacobian_layout"] = "rows legs 1-6, columns X, Y, Z, beta, gamma, delta (dL/dq)";
    out["condition_number"] = fc::stewartConditionNumber(d.J_L_q);
    out["determinant"] = d.J_L_q.determinant();
    out["leg_length_limits"] = {g.leg_length_min, g.leg_length_max};
    out["within_leg_length_limits"] = d.L.minCoeff() >= g.leg_length_min && d.L.maxCoeff() <= g.leg_length_max;
    if (!line_to.empty()) out["line"] = scanLine(g, q, toPose(line_to, "--line-to"), samples);
    requireFiniteResult(out);  // never a null for a number: status 1 and the reason
    std::cout << out.dump(2) << "\n";
    return 0;
  });
}
