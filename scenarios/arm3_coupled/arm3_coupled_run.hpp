#pragma once
// One run of the arm3_coupled scenario: one controller (nnac_cuc, nnac, ac) drives the
// Bullet arm (assets/arm3/arm3.urdf) along the pre-filtered desired signal, in lockstep
// at dt, while the plant receives tau + d(t) + chi(q, q', tau, eta) with eta of (54)
// integrated alongside. The controller is told none of d, chi, eta.

#include "control/model/arm3_model.hpp"
#include "control/nnac_controller.hpp"
#include "engine/render/frame_recorder.hpp"
#include "engine/urdf_model.hpp"
#include "scenarios/arm3_coupled/arm3_coupled_config.hpp"
#include "scenarios/common/config.hpp"

#include <Eigen/Core>

#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace fbsim::scenario {

/// The planar link parameters of a URDF of the arm3 form: three movable joints in a
/// chain, each about its joint frame's z axis, joint origins along the parent's x axis
/// (giving l1, l2), centres of mass on the link's x axis (lc), inertias with z a principal
/// axis (Izz). Link 3 has no distal joint and its length does not enter (51): it is
/// returned as 2 lc3 (the box of assets/arm3/arm3.urdf starts at joint 3 and ends there).
/// @throws engine::ModelError naming the joint or link that does not have this form.
std::array<control::Arm3Link, 3> readArm3Links(const engine::UrdfModel& urdf);

struct Arm3RunResult {
  control::Arm3ControllerKind kind = control::Arm3ControllerKind::kNnacCuc;
  Json summary;                 ///< what summary.json holds
  std::vector<double> t;        ///< every step [s]
  Eigen::MatrixXd e1;           ///< tracking error per step (rows) [rad]
  Eigen::MatrixXd tau;          ///< controller torque per step [N m]
  long steps = 0;
  double wall_seconds = 0.0;    ///< not written to any file (outputs stay deterministic)
  double loop_seconds = 0.0;    ///< wall time of the lockstep loop alone (bench/bench_arm3)
};

/// Runs `kind` with `config` (validated first). With `out_dir`, writes <out_dir>/data.csv
/// and <out_dir>/summary.json.
/// @throws engine::SimulationError naming the controller and time when the run diverges
///   (non-finite state or tracking-error norm above evaluation.max_error_norm);
///   ConfigError / engine::ModelError on bad input.
/// Frames of the motion go to `recorder` when it is not null.
Arm3RunResult runArm3Coupled(const Arm3CoupledConfig& config, control::Arm3ControllerKind kind,
                             const std::optional<std::filesystem::path>& out_dir, bool show_progress = false,
                             engine::FrameRecorder* recorder = nullptr);

/// Side-by-side comparison and the paper's claim (NNAC with CUC tracks better than both
/// baselines) checked on the measurement: comparison.json.
Json compareArm3Runs(const Arm3CoupledConfig& config, const std::vector<Arm3RunResult>& runs);

/// One line per controller and the verdict, for the terminal.
std::string describeArm3Comparison(const Json& comparison);

}  // namespace fbsim::scenario
