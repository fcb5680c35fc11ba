#pragma once
// Loop closure of closed kinematic chains made of Bullet multibodies joined by
// point-to-point (spherical) constraints: the constraint residual, its Jacobian from
// Bullet's own kinematics, and the projection of positions and velocities onto the
// constraint manifold in the metric of the mass matrix of the whole system.
//
// Why the mass metric. Bullet's step solves the constraint rows at the velocity level
// (J(q_n) v_{n+1} = -erp phi / dt) and then integrates positions, so after a step the
// loops are open by O(dt^2) and the velocities violate J(q_{n+1}) v = 0 by O(dt); with a
// solver that has not converged, both are larger. A projection that removes these errors
// must not change the motion the constraint forces would have produced. With the whole
// system's mass matrix M (every body's joint-space inertia, bases included) and the
// stacked constraint Jacobian J,
//   velocities:  v+ = v - M^-1 J^T (J M^-1 J^T)^-1 J v
// is exactly the change a perfectly inelastic constraint impulse lambda makes
// (M dv = J^T lambda): linear and angular momentum are exchanged between the bodies as
// the constraint would exchange them, and since the solver's own impulse solves the same
// equations, the projection completes an unconverged solve instead of overriding it.
// Positions are moved by Gauss-Newton steps of the same form,
//   dx = -M^-1 J^T (J M^-1 J^T)^-1 phi(x),
// so a position error left by unconverged impulses (dx = dt M^-1 J^T dlambda) is removed
// exactly to first order, and no body is displaced by a push that had no reaction.
// (Overwriting some bodies' velocities from the others', as a kinematic "legs follow
// the platform" projection does, injects momentum every step; its sum over a run does
// not shrink with dt and changes the trajectory the run converges to.)
//
// Cut joints of other kinds (revolute, universal, prismatic, fixed) add rows of the same
// form (LoopConstraintKind); a planar mechanism's rows are dependent, so the rows found
// redundant at the assembled configuration can be set aside (dropRedundantRows).
//
// Conventions (Bullet's multi-DOF layout, per body): velocity vector
// [omega_W (3), v_W of the base COM (3), joint rates], generalized forces likewise
// [torque (3), force (3), joint efforts]; fixed-base bodies contribute their joint
// coordinates only. Only bodies whose joints are 1-DOF (revolute, prismatic) or fixed are
// supported.

#include "engine/multibody.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>

#include <LinearMath/btAlignedObjectArray.h>
#include <LinearMath/btMatrix3x3.h>
#include <LinearMath/btQuaternion.h>
#include <LinearMath/btVector3.h>

#include <string>
#include <vector>

class btMultiBody;

namespace fbsim::engine {

/// Which projection runs after each Bullet step.
enum class LoopProjection {
  kNone = 0,                ///< none: Bullet's solver and Baumgarte term alone
  kPositions = 1,           ///< positions only, mass metric (velocities left as the solver made them)
  kPositionsAndVelocities = 2,  ///< positions, then velocities, both in the mass metric (default)
};

/// Parses "none" / "positions" / "positions_and_velocities".
/// @throws std::invalid_argument naming the accepted values otherwise.
LoopProjection parseLoopProjection(const std::string& name);
std::string toString(LoopProjection mode);

/// How a cut joint closes its loop: the rows it removes from the relative motion of its
/// two links (A and B).
enum class LoopConstraintKind {
  kPoint,      ///< spherical: 3 rows, the pivots coincide
  kRevolute,   ///< 5 rows: pivots coincide (3), axis_b stays along axis_a (2)
  kUniversal,  ///< 4 rows: pivots coincide (3), axis_a stays perpendicular to axis_b (1)
  kPrismatic,  ///< 5 rows: no relative rotation (3), pivot_b stays on the line of axis_a through pivot_a (2)
  kFixed,      ///< 6 rows: pivots coincide (3), no relative rotation (3)
};

std::string toString(LoopConstraintKind kind);
/// Number of constraint rows of a kind (3, 5, 4, 5, 6).
int rowCount(LoopConstraintKind kind);

/// A joint closing a loop: the point `pivot_a` of link `link_a` of `body_a` and the
/// point `pivot_b` of link `link_b` of `body_b` are joined as `kind` says. Pivots and axes
/// are given in Bullet's COM frame of their link (the frame btMultiBodyPoint2Point
/// takes); link -1 is the base. `name` appears in error messages.
struct LoopConstraint {
  std::string name;
  LoopConstraintKind kind = LoopConstraintKind::kPoint;
  btMultiBody* body_a = nullptr;
  int link_a = -1;
  Eigen::Vector3d pivot_a = Eigen::Vector3d::Zero();
  btMultiBody* body_b = nullptr;
  int link_b = -1;
  Eigen::Vector3d pivot_b = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_a = Eigen::Vector3d::UnitZ();  ///< revolute, universal, prismatic: unit axis on A
  Eigen::Vector3d axis_b = Eigen::Vector3d::UnitZ();  ///< revolute, universal: unit axis on B
  Eigen::Matrix3d R_ab = Eigen::Matrix3d::Identity();  ///< fixed, prismatic: B's COM frame in A's when closed
};

/// One constraint row at the current positions: its residual phi and the directions
/// such that d(phi)/dt = n_ang . (omega_A - omega_B) + n_lin . (v_A(point_a) - v_B(point_b))
/// (Bullet's convention in btMultiBodyConstraint::fillMultiBodyConstraint).
struct LoopConstraintRow {
  double error = 0.0;
  Eigen::Vector3d n_ang = Eigen::Vector3d::Zero();
  Eigen::Vector3d n_lin = Eigen::Vector3d::Zero();
  Eigen::Vector3d point_a = Eigen::Vector3d::Zero();  ///< world point on A the linear part is taken at
  Eigen::Vector3d point_b = Eigen::Vector3d::Zero();  ///< world point on B
};

/// The rows of `c` (rowCount(c.kind) of them) at the bodies' current positions. The
/// angular rows of kFixed / kPrismatic use the small-angle vector of the relative
/// rotation error, exact in value (zero iff closed) and in its rate at closure.
void loopConstraintRows(const LoopConstraint& c, LoopConstraintRow* rows);

/// How project() obtains J and M^-1 J^T.
enum class LoopAlgebra {
  /// Per body, an explicit joint-space mass matrix (sum over links of m J_c^T J_c +
  /// J_w^T I_W J_w, from Bullet's link masses, inertias and cached frames) inverted once,
  /// and J from the joint axes and pivots: the same quantities as kBulletRows to
  /// rounding (tested), without an articulated-body pass per row.
  kExplicit,
  /// J row by row from Bullet's fillContactJacobianMultiDof, M^-1 J^T column by column
  /// from Bullet's articulated-body algorithm (calcAccelerationDeltasMultiDof) after a
  /// refresh of the articulated inertias (the algebra before issue 11's speed-up).
  kBulletRows,
};

/// The configuration whose mass matrix is the metric of project()'s velocity step.
enum class VelocityMetric {
  /// M at the positions Bullet's step integrated to, before the position iterations
  /// (the default, with Bullet's solvers: docs/stewart.md's accuracy table).
  kIntegrated,
  /// M at the projected positions: the matrix of the next step's direct solve (World's
  /// solver "direct", LoopClosure::solveVelocities), which then reuses the velocity
  /// step's factorisation instead of forming its own (an O(dt^2) change of the metric).
  kProjected,
};

struct LoopProjectionOptions {
  LoopAlgebra algebra = LoopAlgebra::kExplicit;
  double position_tolerance = 1e-13;  ///< [m] stop the Newton iteration below this residual
  int max_iterations = 8;             ///< Gauss-Newton iterations on the positions
  /// Refuse a step whose residual before projection exceeds this [m]: the chain has come
  /// apart and a projection would teleport bodies rather than correct drift.
  double max_correctable_error = 1e-2;
  /// Where project()'s velocity step takes M, the metric of the projection (kExplicit;
  /// kBulletRows always uses the integrated positions').
  VelocityMetric velocity_metric = VelocityMetric::kIntegrated;
  /// kProjected: solveVelocities takes J, M^-1 J^T and the factors of J M^-1 J^T from the
  /// last project() with velocities when the bodies have not moved since (positions
  /// compared bit for bit): the numbers it would form itself from the same positions.
  bool reuse_factorization = true;
  /// kExplicit: when the rows have the block-arrow shape of a Stewart-type parallel robot
  /// (one hub body of 6 coordinates touching every row, e.g. the floating platform, and
  /// every other body a leg of 3 coordinates touching 3 rows of its own), J M^-1 J^T =
  /// D + U M_hub^-1 U^T is solved by Woodbury through the legs' 3 x 3 blocks D and one
  /// 6 x 6 matrix instead of one dense factorisation: the same solution to rounding.
  /// Off, another shape, or a leg's block near singular (formStructured): the dense LDL^T.
  bool structured_solve = true;
};

/// What one projection did.
/// What an assembly did (LoopClosure::assemble).
struct LoopAssemblyReport {
  double error_before = 0.0;  ///< largest constraint residual norm before [m, rad]
  double error_after = 0.0;   ///< after
  int iterations = 0;
};

struct LoopProjectionReport {
  double position_error_before = 0.0;  ///< [m] largest pivot distance before
  double position_error_after = 0.0;   ///< [m] after the position iterations (= before for kNone)
  double velocity_error_before = 0.0;  ///< [m/s] largest relative pivot velocity before
  double velocity_error_after = 0.0;   ///< [m/s] after (= before unless velocities are projected)
  int iterations = 0;                  ///< position iterations used
};

/// Thrown when the constraint Jacobian is rank deficient (redundant or degenerate loops)
/// or the chain cannot be brought back onto the manifold.
class LoopClosureError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class LoopClosure {
 public:
  /// @throws std::invalid_argument when a constraint names no body, a link that does not
  ///   exist, or a body with a multi-DOF joint.
  explicit LoopClosure(std::vector<LoopConstraint> constraints, LoopProjectionOptions options = {});

  [[nodiscard]] const std::vector<LoopConstraint>& constraints() const { return constraints_; }
  /// Number of rows of the stacked residual (3 per point constraint, rowCount per kind).
  [[nodiscard]] int numRows() const { return rows_; }
  /// First row of constraint k in the stacked residual.
  [[nodiscard]] int rowOffset(int k) const { return row_offset_.at(static_cast<std::size_t>(k)); }
  /// Index in the stacked velocity vector of Bullet dof `bt_dof` (0..5 base, 6+ joints)
  /// of `body`; -1 when the body is not part of the closure or the dof is a fixed base's.
  [[nodiscard]] int stackedIndex(const btMultiBody* body, int bt_dof) const;
  /// Number of generalized velocities of the stacked system (bases of floating bodies
  /// included, fixed bases excluded).
  [[nodiscard]] int numVelocities() const { return n_; }

  /// Largest residual of a constraint: the distance [m] between the two pivots of a
  /// point constraint, the norm of its rows' residuals [m, rad] for the other kinds.
  [[nodiscard]] double positionError() const;
  /// Largest relative velocity [m/s] of the two pivots of a point constraint (the norm
  /// of J v over the constraint's rows for the other kinds).
  [[nodiscard]] double velocityError() const;

  /// Residual phi (numRows): pivot_a - pivot_b in world for a point constraint, the rows
  /// of loopConstraintRows otherwise, constraint by constraint.
  [[nodiscard]] Eigen::VectorXd residual() const;
  /// Stacked constraint Jacobian J (numRows x n) with J v = d(phi)/dt, from Bullet's
  /// fillConstraintJacobianMultiDof at the current positions.
  [[nodiscard]] Eigen::MatrixXd jacobian() const;
  /// The stacked generalized velocity v (n).
  [[nodiscard]] Eigen::VectorXd velocities() const;
  /// M^-1 J^T (n x 3K) from Bullet's articulated-body algorithm at the current positions
  /// (the inertias are recomputed first).
  [[nodiscard]] Eigen::MatrixXd inverseMassTimesJacobianT(const Eigen::MatrixXd& J);
  /// Moves positions (and, for kPositionsAndVelocities, velocities) onto the manifold.
  /// Joint efforts and forces accumulated for the next step are kept.
  /// @throws LoopClosureError when the residual exceeds max_correctable_error, J M^-1 J^T
  ///   is singular, or the iteration does not reach the tolerance.
  LoopProjectionReport project(LoopProjection mode);

  /// The velocity-level solve of every constraint row at the current positions, as one
  /// dense factorisation: v+ = v + M^-1 J^T lambda with (J M^-1 J^T) lambda =
  /// -(J v + erp phi / dt), i.e. the converged solution of the rows Bullet's solvers
  /// iterate on (Baumgarte factor erp, no impulse cap). World's "direct" solver calls it
  /// between Bullet's articulated-body pass and its position integration. Uses the
  /// links' cached world frames (btMultiBody::forwardKinematics at these positions).
  /// @throws LoopClosureError when J M^-1 J^T is singular.
  void solveVelocities(double dt, double erp);
  [[nodiscard]] const LoopProjectionOptions& options() const { return options_; }
  /// The rows have the block-arrow shape the structured solve handles (a hub of 6
  /// coordinates, legs of 3 coordinates and 3 rows each), and the last factorisation
  /// used it (LoopProjectionOptions::structured_solve).
  [[nodiscard]] bool hasBlockArrowRows() const { return hub_ >= 0; }
  [[nodiscard]] bool lastSolveStructured() const { return structured_; }
  /// Replaces the options (e.g. velocity_metric kProjected, which the models set when the
  /// closure serves World's direct solve). @throws std::invalid_argument as the constructor.
  void setOptions(const LoopProjectionOptions& options);

  /// kExplicit's J (numRows x n) and block-diagonal M^-1 (n x n) at the current
  /// positions (runs Bullet's forward kinematics first), for tests against jacobian()
  /// and inverseMassTimesJacobianT().
  [[nodiscard]] Eigen::MatrixXd explicitJacobian();
  [[nodiscard]] Eigen::MatrixXd explicitInverseMassMatrix();

  /// The explicit algebra for Bullet's solver rows (ExplicitPointConstraint): J of every
  /// row (numRows x n, all rows whatever dropRedundantRows left active) and M^-1 J^T
  /// (n x numRows) from the links' cached frames, i.e. at the positions of Bullet's
  /// forward kinematics in the current step. Formed only when the stacked positions
  /// differ bit for bit from those of the last formation: the constraints of one step
  /// (created one after the other by Bullet's solver, in an order of its choosing) share
  /// one formation, and equal positions give equal matrices.
  void updateSolverRows();
  [[nodiscard]] const Eigen::MatrixXd& solverJacobian() const { return solver_J_; }
  [[nodiscard]] const Eigen::MatrixXd& solverInverseMassTimesJacobianT() const { return solver_MinvJt_; }
  /// How many times updateSolverRows formed the matrices (tests: once per step).
  [[nodiscard]] long solverRowFormations() const { return solver_formations_; }

  /// Assembly: Gauss-Newton (minimum-norm steps) on the positions until every residual is
  /// below `tolerance`, the stacked coordinates listed in `held` (e.g. the actuated
  /// joints) kept where they are. Velocities are not touched.
  /// @throws LoopClosureError naming the constraint with the largest residual and its
  ///   value when the loops cannot be closed in `max_iterations`.
  LoopAssemblyReport assemble(const std::vector<int>& held, double tolerance = 1e-13, int max_iterations = 50);

  /// Finds the rows that depend on the others at the current positions (rank-revealing
  /// QR of J^T, relative tolerance `rank_tolerance`) and leaves them out of the
  /// projection (a planar mechanism's out-of-plane rows). Call at an assembled,
  /// non-singular configuration.
  /// @return the dropped rows as "constraint name: row r".
  std::vector<std::string> dropRedundantRows(double rank_tolerance = 1e-9);
  /// Moves every body by dx (stacked layout): joint coordinates added, a floating base
  /// rotated by the world rotation vector dx[0:3] and shifted by dx[3:6]; Bullet's cached
  /// transforms updated. Velocities and forces untouched.
  void applyPositionStep(const Eigen::VectorXd& dx);
  /// Rows the projection uses (all unless dropRedundantRows removed some).
  [[nodiscard]] const std::vector<int>& activeRows() const { return active_rows_; }

 private:
  // A 1-DOF joint moving a link: the joint's own link, its column among the body's
  // stacked entries, whether it turns (revolute) or slides (prismatic).
  struct ChainJoint {
    int link = 0;
    int col = 0;
    bool revolute = false;
  };
  struct Body {
    btMultiBody* body = nullptr;
    int offset = 0;      // first index in the stacked vector
    int bt_first = 0;    // first Bullet dof index used (0 floating, 6 fixed)
    int size = 0;        // number of stacked entries
    bool fixed_base = true;
    // The joints moving link l, from l down to the base (its chain, fixed joints left
    // out): chain[chain_begin[l] .. chain_begin[l + 1]). Bullet's topology is fixed once
    // a multibody is finalised, so this is read once.
    std::vector<int> chain_begin;
    std::vector<ChainJoint> chain;
    std::vector<int> dof_links;  // the links with a 1-DOF joint, in order (their coordinates)
  };
  int bodyIndex(const btMultiBody* b) const;
  void refreshInertias();
  void applyVelocityStep(const Eigen::VectorXd& dv);
  // applyPositionStep in two parts: the coordinates (what residual() reads), then Bullet's
  // forward kinematics and collider transforms of every body.
  void movePositions(const Eigen::VectorXd& dx);
  void updateFrames();
  // The same computations as residual(), jacobian(), velocities() and
  // inverseMassTimesJacobianT(), written into `out` (sized once, no allocation after).
  void residualInto(Eigen::VectorXd& out) const;
  // residualInto's value from the frames refreshExplicit read (each pivot one rotation
  // from its link's frame instead of Bullet's walk down the chain; the same point to
  // rounding); residualInto itself where a constraint is not a point joint.
  void residualFromFramesInto(Eigen::VectorXd& out) const;
  void jacobianInto(Eigen::MatrixXd& J) const;
  void velocitiesInto(Eigen::VectorXd& v) const;
  void inverseMassTimesJacobianTInto(const Eigen::MatrixXd& J, Eigen::MatrixXd& MinvJt);
  // Factorises W = J M^-1 J^T into ldlt_. @throws LoopClosureError when rank deficient.
  void factor(const Eigen::MatrixXd& W);
  // kExplicit: reads every body's link frames (after refreshing the links' cached world
  // transforms, refreshLinkTransforms, when `forward_kinematics`), and with `mass` its M
  // and M^-1 (BodyFrames::Minv).
  void refreshExplicit(bool forward_kinematics, bool mass);
  // Every body's M and M^-1 from the frames last read (refreshExplicit with `mass`).
  void refreshMasses();
  // Translational (jv) and angular (jw) velocity Jacobian columns of the world point p
  // fixed on `link` of body k, from the frames refreshExplicit read.
  void pointJacobian(int k, int link, const Eigen::Vector3d& p) const;
  // Calls fn(col, v, w) for each column of body k that moves the world point p fixed on
  // `link` (from the frames read): the floating base's six (the three turning ones, then
  // the three sliding ones), then the joints of the link's chain from the link down; v the
  // point's velocity per unit rate of the column, w its angular velocity (nullptr for a
  // column that only slides). The one place the columns' kinematics are written out.
  template <class Fn>
  void forEachColumnMoving(int k, int link, const Eigen::Vector3d& p, Fn&& fn) const;
  // A point constraint's side between two bodies: sign times the point's translational
  // Jacobian on body k written into J's rows r0..r0+2 (only the columns that move it).
  void writePointColumns(int k, int link, const Eigen::Vector3d& p, double sign, int r0, Eigen::MatrixXd& J) const;
  void explicitJacobianInto(Eigen::MatrixXd& J) const;
  // The products of the active rows' J_ with the block-diagonal M^-1, by loops over each
  // body's own rows and columns (no dense product over the zero blocks).
  void explicitMinvJt();
  struct BodyFrames;
  // out = M^-1 J^T of Jm's rows, body by body over the rows `body_rows` lists (rows or
  // all_rows); the bodies' Jb, Ab keep Jm's blocks and Jb M^-1.
  void minvJtInto(const Eigen::MatrixXd& Jm, std::vector<int> BodyFrames::*body_rows, Eigen::MatrixXd& out);                                                // MinvJt_ = M^-1 J_^T
  void explicitW();                                                     // W_ = J_ MinvJt_
  void explicitFactor();                                                // W_ = L diag(d) L^T
  void explicitSolve(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;  // W_ x = b
  void explicitJTimes(const Eigen::VectorXd& v, Eigen::VectorXd& out) const;       // out = J_ v
  // The factorisation of J_ M^-1 J_^T, structured where the rows allow (structured_) or
  // dense (MinvJt_, L_, d_), and its uses: x = W^-1 b, out = -M^-1 J_^T x.
  void formFactors();
  bool formStructured();  // false: a leg's block is singular (the dense path then)
  void solveFactors(const Eigen::VectorXd& b, Eigen::VectorXd& x) const;
  void impulseFromFactors(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;
  void findStructure();  // hub_ and leaves_ from the active rows
  void explicitMinvJtTimes(const Eigen::VectorXd& x, Eigen::VectorXd& out) const;  // out = -MinvJt_ x
  void updateBodyRows();
  void jacobianFor(Eigen::MatrixXd& J);  // J of the active rows, per options_.algebra

  // The stacked positions as stored by Bullet (base position and orientation of a
  // floating body, joint coordinates), for the bit-for-bit check of factor_q_.
  void positionsInto(std::vector<double>& q) const;
  bool atPositions(const std::vector<double>& q) const;  // the bodies are at q, bit for bit
  bool atFactorPositions() const;
  void keepFactorisation();  // J_, MinvJt_, L_, d_, phi_ are those of the current positions

  double worstOf(const Eigen::VectorXd& stacked) const;  // largest per-constraint norm
  double residualError(const Eigen::VectorXd& phi) const;  // positionError() of residualInto's phi
  Eigen::VectorXd activeOf(const Eigen::VectorXd& stacked) const;
  Eigen::MatrixXd activeOf(const Eigen::MatrixXd& stacked) const;

  std::vector<LoopConstraint> constraints_;
  std::vector<int> row_offset_;  // per constraint, then the total
  int rows_ = 0;
  std::vector<int> active_rows_;
  bool all_active_ = true;
  LoopProjectionOptions options_;
  std::vector<Body> bodies_;
  std::vector<std::pair<int, int>> constraint_bodies_;  // body indices of a and b
  int n_ = 0;

  // Workspace of project() and the kinematics calls (Bullet's scratch arrays, per-row
  // buffers, the stacked matrices): kept between calls so a step allocates nothing.
  struct Workspace {
    btAlignedObjectArray<btScalar> r;
    btAlignedObjectArray<btVector3> v;
    btAlignedObjectArray<btMatrix3x3> m;
    btAlignedObjectArray<btQuaternion> w2l;
    btAlignedObjectArray<btVector3> lo;
    std::vector<btScalar> row, force, accel;
  };
  mutable Workspace ws_;
  // kExplicit: per body, its links' world frames, its mass matrix and inverse (row-major
  // size x size), the active rows that touch it.
  struct BodyFrames {
    std::vector<Eigen::Matrix3d> R;       // link COM frames
    std::vector<Eigen::Vector3d> c;       // link COMs
    std::vector<Eigen::Vector3d> axis;    // joint axes (revolute, prismatic), world
    std::vector<Eigen::Vector3d> pivot;   // joint pivots, world
    Eigen::Matrix3d R_base = Eigen::Matrix3d::Identity();
    Eigen::Vector3d c_base = Eigen::Vector3d::Zero();
    std::vector<double> M, Minv;
    mutable std::vector<Eigen::Vector3d> jv, jw;  // pointJacobian's output
    // The mass matrix's scratch, per column moving a link: its coordinate, the COM's
    // velocity per unit rate, the angular one in the link's COM frame (if it turns it).
    std::vector<int> mass_col;
    std::vector<Eigen::Vector3d> mass_v, mass_w;
    std::vector<char> mass_turns;
    std::vector<int> rows;      // the active rows touching the body (J_'s numbering)
    std::vector<int> all_rows;  // every row touching it (the stacked numbering, rows_)
    // A point fixed on `link` (-1: the base), given in its COM frame, in world.
    [[nodiscard]] Eigen::Vector3d pointWorld(int link, const Eigen::Vector3d& p) const {
      if (link < 0) return c_base + R_base * p;
      const auto ul = static_cast<std::size_t>(link);
      return c[ul] + R[ul] * p;
    }
    std::vector<double> Jb, Ab;  // J's block of these rows and columns, and Jb M^-1 (row-major)
    // The structured solve's hub: M before its inversion (row-major).
    std::vector<double> Mfull;
  };
  std::vector<BodyFrames> frames_;
  Eigen::MatrixXd J_all_;
  std::vector<double> L_, d_, t_;  // explicitFactor: W = L diag(d) L^T, L row-major
  Eigen::MatrixXd J_, MinvJt_, W_;
  Eigen::VectorXd phi_, v_, Jv_, lambda_, dx_;
  mutable Eigen::VectorXd phi_scratch_;  // positionError's residual
  Eigen::LDLT<Eigen::MatrixXd> ldlt_;
  // kExplicit: the factorisation kept between calls. factor_valid_: J_, MinvJt_, L_, d_
  // (with M^-1 of these positions, the active rows) and phi_factor_ belong to the
  // positions factor_q_.
  std::vector<double> factor_q_;
  Eigen::VectorXd phi_factor_;
  bool factor_valid_ = false;
  // updateSolverRows: J and M^-1 J^T of every row, the positions they belong to.
  Eigen::MatrixXd solver_J_, solver_MinvJt_;
  std::vector<double> solver_q_;
  bool solver_valid_ = false;
  // project()'s J at its final positions solver_J_q_, kept in solver_J_ for the next rows.
  std::vector<double> solver_J_q_;
  bool solver_J_kept_ = false;
  long solver_formations_ = 0;
  // Block-arrow structure (findStructure): the hub body (6 coordinates) or -1, and its
  // legs (3 coordinates, 3 rows each) with their blocks of the structured solve.
  using Matrix6 = Eigen::Matrix<double, 6, 6>;
  struct Leaf {
    int body = 0;
    int rows[3] = {0, 0, 0};                 // active rows, ascending
    Eigen::Matrix3d J = Eigen::Matrix3d::Zero();     // J's leg block
    Eigen::Matrix3d Dinv = Eigen::Matrix3d::Zero();  // (J M_l^-1 J^T)^-1
    Eigen::Matrix<double, 3, 6> U = Eigen::Matrix<double, 3, 6>::Zero();  // J's hub block of these rows
    Eigen::Matrix<double, 3, 6> V = Eigen::Matrix<double, 3, 6>::Zero();  // Dinv U
  };
  int hub_ = -1;
  std::vector<Leaf> leaves_;
  bool structured_ = false;  // the current factors are the structured ones
  // K = L L^T of the structured solve (K = M_hub + sum over the legs of U^T V): a 6 x 6
  // Cholesky that keeps the reciprocals of L's diagonal, so a solve has no division.
  struct Cholesky6 {
    Matrix6 L = Matrix6::Zero();  // lower triangle used
    Eigen::Matrix<double, 6, 1> inv_diag = Eigen::Matrix<double, 6, 1>::Zero();
    bool compute(const Matrix6& K);  // false when K is not positive definite
    [[nodiscard]] Eigen::Matrix<double, 6, 1> solve(const Eigen::Matrix<double, 6, 1>& z) const;
  };
  Cholesky6 K_chol_;
};

}  // namespace fbsim::engine
