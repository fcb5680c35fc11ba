#pragma once
// Reading a Stewart geometry file (JSON, format: docs/stewart_kinematics.md) into the model
// layer's StewartGeometry. File parsing is kept apart from the model (control/model/ is
// Eigen only): the reader checks the text, the fields and their types, then hands the
// struct to validateStewartGeometry for the physical checks.

#include "control/model/stewart_geometry.hpp"

#include <nlohmann/json_fwd.hpp>

#include <string>

namespace fbsim::control {

/// Limits of the geometry file reader (docs/reliability.md, "Parsers").
/// A geometry file is about 2 kB; larger than this is not a geometry file.
inline constexpr std::uintmax_t kStewartMaxFileBytes = 1u << 20;  // 1 MiB
/// Deepest nesting of arrays/objects in a geometry file (the format nests 3 levels).
inline constexpr int kStewartMaxJsonDepth = 16;
/// Loads and validates a geometry file (format: docs/stewart_kinematics.md).
/// @throws StewartGeometryError naming the file and the field when the file is missing,
///   a folder, larger than kStewartMaxFileBytes, unreadable, not JSON (nested deeper than
///   kStewartMaxJsonDepth, a number beyond a double's range), has a missing/unknown/
///   wrongly typed or sized field, a non-positive mass/length/inertia, inertia violating
///   the triangle inequality, a COM outside its part, base joints off z = 0, bad leg
///   limits, home-pose leg lengths outside the limits, or a degenerate layout: joints at
///   fewer than 3 distinct points or on one line, the same leg twice, or cond(J_L) at the
///   home pose above kStewartMaxHomeConditionNumber.
StewartGeometry loadStewartGeometry(const std::string& path);

/// As loadStewartGeometry, from the text of a geometry file; `source` names it.
StewartGeometry stewartGeometryFromText(const std::string& text, const std::string& source);

/// Same as loadStewartGeometry for already parsed JSON; `source` names it in messages.
/// @throws StewartGeometryError as loadStewartGeometry.
StewartGeometry stewartGeometryFromJson(const nlohmann::json& j, const std::string& source);

/// Path of preset `name` inside an assets directory: <assets_dir>/stewart/<name>.json.
/// @throws StewartGeometryError when the name is empty or contains a path separator or
///   when the file does not exist.
std::string stewartPresetPath(const std::string& assets_dir, const std::string& name);

}  // namespace fbsim::control
