// The ALE incompressible Navier–Stokes projection solver of reference paper §2.2 (eq. 2,
// 4a–c, STEP 1–3) on a FlowGrid. Nondimensional: Re = U L / ν, velocities in U, lengths in L.
//
// One step n → n+1 (docs/method.md "Navier–Stokes projection solver" has the details and the
// measurements behind each choice). The unknown pressure is q = (pⁿ + p^{n+1})/2, the
// Crank–Nicolson pressure of (4a-b), solved for directly (so the alternating mode
// p^{n+1} = −pⁿ that (4a-c) admit cannot grow), either incrementally, q^{n+1/2} = q^{n−1/2} + φ,
// or in total, q^{n+1/2} = φ (FlowParams::pressure_form):
//   STEP 1  u* = uⁿ + Δt/2 [F(u^{n+1}) + F(uⁿ)] [− Δt ∇q^{n−1/2}],  F(u) = −((u − u^g)·∇)u + ∇²u/Re,
//           on fluid nodes, F(u^{n+1}) at the latest iterate: node-wise point-Jacobi or one sparse
//           solve for all components (FlowParams::momentum); velocity-boundary nodes
//           u* = g + Δt ∇φ, so that u^{n+1} = g there once the iteration has converged;
//   STEP 2  ∇²φ = (1/Δt) ∇·u* on fluid nodes (relaxed total form: (1/Δt) ∇·(u* − uⁿ) +
//           ∇·(uⁿ + u^{n+1})/(2τ)); on boundary nodes the condition of
//           BoundaryCondition (n·∇q from the momentum equation at t^{n+1/2}, n·∇q = 0, or q = 0);
//   STEP 3  u^{n+1} = u* − Δt ∇φ on fluid nodes;
// repeated until the largest change of u^{n+1} between two iterations is below the tolerance.
// With only Neumann pressure conditions the pressure matrix is singular (constants): one fluid
// node is pinned and the right-hand side is made compatible with the left null vector (the
// incompatible part, a truncation-size constant, is removed from the fluid rows); the
// returned pressure has zero mean over the nodes.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/types.hpp"
#include "flapfsi/flow/flow_grid.hpp"
#include "flapfsi/linalg/solver.hpp"

#include <array>
#include <limits>
#include <memory>
#include <string>
#include <vector>

namespace flapfsi::flow {

/// A run that stops because the numbers went bad: NaN/Inf, a CFL overshoot, a projection
/// iteration or pressure solve that did not converge. The message names which, the step and
/// the node (id, position, role).
class FlowDivergence : public NumericalError {
 public:
  FlowDivergence(const std::string& what, const char* file, int line, std::string reason)
      : NumericalError(what, file, line), reason_(std::move(reason)) {}
  /// "nan", "cfl", "projection", "pressure" or "momentum".
  const std::string& reason() const { return reason_; }

 private:
  std::string reason_;
};

struct FlowParams {
  double reynolds = 100.0;
  /// Time step; 0 = from cfl and the viscous limit below at the reference velocity.
  double dt = 0.0;
  double cfl = 0.5;                ///< Δt ≤ cfl h_min / U (U = max(|u|, reference_velocity))
  double viscous_limit = 0.0;      ///< Δt ≤ viscous_limit Re h_min² when > 0 (0: no limit)
  double reference_velocity = 1.0;
  /// Stop with FlowDivergence when max|u| Δt / h_min exceeds this.
  double cfl_max = 2.0;
  int max_iterations = 50;         ///< projection iterations per step
  double tolerance = 1e-8;         ///< on max|Δu| / max(max|u|, reference_velocity)
  /// The projection iteration also stops when the change predicted for the next iteration,
  /// min(1, R) · max|Δu|, is below the tolerance, R the iteration's contraction rate measured
  /// as R ← max(0.3 R, Δ_k / Δ_{k−1}) (the corrector convergence test of SUNDIALS' CVODE,
  /// Hindmarsh et al. 2005; R starts at 1). The accepted iterate then differs from the one a
  /// further iteration would give by about that predicted change, less than the tolerance.
  /// R is kept from step to step and used already in the first iteration, for this many steps
  /// after the one that measured it; then the test falls back to the measured change until a
  /// step that iterates at least twice measures R again. On
  /// a developed flow, where the second iteration only confirms the first (sphere at D/14:
  /// Δ 2.9·10⁻⁶ then 9·10⁻⁹, R = 0.003, tolerance 10⁻⁶), most steps take one iteration.
  /// 0: stop only on the measured change (the rule before 2026-12-18).
  int convergence_rate_steps = 10;
  int momentum_sweeps = 2;         ///< point-Jacobi sweeps of STEP 1 per iteration
  /// STEP 1: "jacobi" (node-wise point-Jacobi sweeps, the paper's "done separately on each
  /// node"), "implicit" (a sparse solve with the Picard-linearised convection, the components
  /// together as one system with the shared matrix;
  /// needed when Δt |∇u| or ν Δt / h_min² is large, e.g. thin layers at walls), "auto" (implicit
  /// when there are GFD fluid nodes).
  std::string momentum = "auto";
  double momentum_rtol = 1e-10;    ///< relative residual of the implicit momentum solves
  /// Inexact momentum solves: projection iteration k stops its momentum solves once the
  /// residual's 2-norm (which bounds its largest entry) is below momentum_forcing times the
  /// previous iteration's largest change (in velocity units), or at momentum_rtol, whichever
  /// comes first; iteration 0 uses the previous step's first change. Early iterations, whose
  /// iterate is still far from the fixed point, then stop sooner; near convergence the bound
  /// is far below the change being tested. 0: every solve to momentum_rtol.
  double momentum_forcing = 0.1;
  /// Inexact Krylov pressure solves, the same idea: iteration k's solve may stop once the
  /// residual's 2-norm is below pressure_forcing · π · (previous largest change) / (Δt · D), D
  /// the diagonal of the nodes' bounding box — a velocity error Δt G L⁻¹ r at most
  /// pressure_forcing times that change, L⁻¹'s largest gain on the box being about (D/π)² and
  /// G's π/D — or at the Krylov rtol, whichever comes first. 0: every solve to rtol.
  double pressure_forcing = 0.1;
  /// The viscous term ∇²u/Re of the momentum-equation pressure condition: "laplacian" (the
  /// paper's), "rotational" (−∇×∇×u/Re, equal for ∇·u = 0; far less sensitive to the
  /// non-solenoidal error next to walls) or "none".
  std::string pressure_bc_viscous = "rotational";
  /// Pressure solver: "direct" (UMFPACK factorisation cached for the run) or "krylov" with any
  /// Krylov setting of linalg::SolverParams (type cg/bicgstab/gmres, preconditioner
  /// none/jacobi on the assembled matrix, or multigrid: the matrix as a linalg::HybridOperator,
  /// vertex multigrid on the background lattice, Jacobi on the meshless rows).
  std::string pressure_solver = "direct";
  linalg::SolverParams krylov = linalg::SolverParams{}.with_type("bicgstab").with_preconditioner("jacobi").with_rtol(1e-10).with_max_iterations(5000);
  /// "incremental": q^{n+1/2} = q^{n−1/2} + φ — second order in time, but on GFD nodes the
  /// pressure recursion q ← (I − L⁻¹DG) q amplifies rough modes (measured up to 1.17 per step);
  /// "total": solve for q^{n+1/2} itself, the Poisson source D u*/Δt removing all of the
  /// divergence D uⁿ every step — stable on GFD nodes, but the approximate projection (DG ≠ ∇²)
  /// then leaves a time error of order Δt h² (first order in Δt);
  /// "relaxed": the total form with the source D(u* − uⁿ)/Δt + D(uⁿ + u^{n+1})/(2τ), τ =
  /// divergence_relaxation_time: a step is Crank–Nicolson for the fixed system
  /// du/dt = P̃F(u) − G L⁻¹D u/τ (P̃ = I − G L⁻¹D), second order in time, the divergence relaxed
  /// at the rate 1/τ whatever Δt;
  /// "auto": incremental on all-Cartesian grids, relaxed when there are GFD fluid nodes.
  std::string pressure_form = "auto";
  /// τ of pressure_form "relaxed", in the solver's time unit; 0: h_min / reference_velocity
  /// (2 Δt at CFL 0.5). Steady states satisfy G L⁻¹D u = τ P̃F(u) (the total form's with Δt in
  /// place of τ): the divergence left by the approximate projection is of order τ h² |F|, a
  /// (second-order) space error. τ much below Δt slows the projection iteration, whose
  /// contraction includes β = Δt/(2τ) times the eigenvalues λ of L⁻¹DG (up to about 1; with
  /// τ = Δt_f/2 the Taylor–Green patch runs at Δt > Δt_f did not converge) — β|1 − λ|/(1 + β)
  /// with relaxed_implicit_divergence, which still fails where λ lies far from 1 (Δt = 40τ).
  double divergence_relaxation_time = 0.0;
  /// The relaxed form's iterate term D u^{k}/(2τ), lagged by one projection iteration, makes
  /// that iteration contract only by β λ per iteration (β = Δt/(2τ), λ the eigenvalues of
  /// L⁻¹DG, about 1 on smooth fields): 0.25 at the default τ. When true the Poisson equation
  /// of iteration k+1 is (1 + β) L φ^{k+1} = source + β L φ^k — the iterate's divergence taken
  /// with the new φ through L ≈ DG, the lagged β L φ^k keeping the fixed point (the step's
  /// result) unchanged — and the contraction falls to β |1 − λ| / (1 + β).
  bool relaxed_implicit_divergence = true;
  /// Strength α of a per-step biharmonic filter u −= α h⁴ ∇²∇²u on the fluid GFD nodes
  /// (meshless and Cartesian interface); 0 = off. GFD operators on scattered nodes leave a few
  /// rough modes slightly amplified by the projection (|eigenvalue| up to 1.02 per step
  /// measured); the filter damps them by 1 − α (h²λ)² and changes smooth fields by O(h⁴).
  /// α is the strength per CFL step Δt_f = cfl h_min / reference_velocity; a run with another
  /// Δt applies α Δt/Δt_f per step, so the filter is a fixed term of the semi-discrete system
  /// (its error does not grow as Δt falls).
  double gfd_filter = 0.01;
  /// Each GFD node's filter strength per its own CFL step cfl hᵢ/U instead of the smallest
  /// spacing's Δt_f: α (h_min/hᵢ) per Δt_f on node i (the default since 2026-12-17). The
  /// global scaling (false, the default before) makes the filter on a cloud's outer layers
  /// (hᵢ ≈ h ≫ h_min) a hyperviscosity α hᵢ⁴/Δt_f that on a wavelength of one sphere diameter
  /// exceeds ν at h = D/4 (Re = 100) and halves the sphere's recirculation length (0.35 D
  /// against 0.65 D with this option, the drag 0.2 % apart); the finest layers keep their
  /// damping (docs/validation.md: the sphere's wake and grid study, the cylinder).
  bool gfd_filter_local_step = true;
  /// The filter's half at the iterate, lagged by one projection iteration, contracts that
  /// iteration only by about α (h²λ)²/2 per iteration on the roughest GFD modes (measured: the
  /// slowest mode of the sphere's cloud). After each implicit momentum solve this many local
  /// Richardson sweeps of w = v − ½α h⁴∇⁴(w − u^k) on the GFD fluid rows (v the solve's result,
  /// u^k the iterate; the momentum matrix taken as I there) take that half implicitly; the
  /// correction vanishes at convergence, so the step's result is unchanged. 0: lagged.
  int gfd_filter_sweeps = 3;
  /// u* = g + Δt/2 ∇φ on velocity boundaries (instead of u* = g): makes u^{n+1} = u* − Δt/2 ∇φ
  /// hold on every node at convergence, at the price of more projection iterations.
  bool boundary_correction = true;
  /// The projection iteration's first iterate: the velocity and the pressure of the last
  /// steps extrapolated to the new step by a polynomial in time of this degree. 0: uⁿ and
  /// q^{n−1/2}; 1: 2uⁿ − u^{n−1}; 2: 3uⁿ − 3u^{n−1} + u^{n−2} (the pressure likewise: q^{n+1/2}
  /// in the total and relaxed forms, φ = q^{n+1/2} − q^{n−1/2} in the incremental form). Only
  /// the iteration's start changes, not its fixed point (the step's result, to the iteration
  /// tolerance). On a smooth flow the first iterate's error is O(Δt^(degree+1)), so fewer
  /// iterations reach the tolerance: bench_flow's D/5 sphere takes 2.0 instead of 4.3 per step
  /// (steps 61–63) with 2 against the scheme before 2026-12-18 (velocity linear, the relaxed
  /// form's pressure not extrapolated; docs/method.md).
  int extrapolation_order = 2;
  /// initialise() projects the initial velocity once, u0 ← u0 − G L⁻¹ D u0 (the discrete
  /// Poisson operator with homogeneous data: n·∇φ = 0 on velocity boundaries, φ = 0 on outflow),
  /// then applies the boundary values again. An impulsive start (u0 = U with no-slip on a body,
  /// ∇·u0 of order U/h on the first layers) then begins closer to the potential-like flow that
  /// its first steps build. Partial: the projection is approximate (D G ≠ L) and the no-slip
  /// values set afterwards leave the wall's vortex sheet (2-D cylinder: max |∇·u| on fluid
  /// nodes halved; 11–13 % fewer projection iterations in the first three steps with the iterate
  /// terms lagged, none with the default implicit ones: 38 against 37).
  bool project_initial = false;

  double time_step(double h_min) const;
  /// The CFL step Δt_f = cfl h_min / reference_velocity (the step of a run with dt = 0 and no
  /// viscous limit; the time scale of gfd_filter's strength).
  double cfl_step(double h_min) const;
  void validate() const;
};

/// Velocity (dim components) and pressure on every node.
struct FlowState {
  double t = 0.0;
  long step = 0;
  std::array<VecX, 3> u;  ///< u[c][node]; u[2] is zero in 2-D
  VecX p;       ///< pressure at t (extrapolated from the two last mid-step pressures)
  VecX p_half;  ///< the scheme's pressure, q = (pⁿ + p^{n+1})/2, at t − Δt/2
};

struct StepReport {
  int iterations = 0;
  double change = 0.0;              ///< last max|Δu| (relative, see tolerance)
  /// The first iteration's max|Δu| (relative): how far the extrapolated first iterate was from
  /// the first update (FlowParams::extrapolation_order).
  double first_change = 0.0;
  /// The contraction-rate estimate R the step's last convergence test used (1 when none was
  /// measured yet or FlowParams::convergence_rate_steps is 0).
  double rate = 1.0;
  int pressure_iterations = 0;      ///< Krylov iterations in this step (0 for direct)
  int momentum_iterations = 0;      ///< BiCGStab iterations of implicit STEP 1 in this step (all components in one solve)
  double max_divergence = 0.0;      ///< max |∇·u^{n+1}| on fluid nodes
  double cfl = 0.0;
  double seconds_momentum = 0.0, seconds_pressure = 0.0, seconds_correct = 0.0;
};

/// Force and moment of the fluid on one part: ∮ σ·n dA over its surface nodes (n out of the
/// body), σ = −p I + (∇u + ∇uᵀ)/Re, moment about `about`. The viscous traction is taken
/// tangential (its normal part vanishes on a rigidly moving no-slip wall) and from the surface
/// nodes' full-degree gradients (FlowGrid::traction_stencils).
struct PartLoad {
  int part = -1;
  Vec3 force = Vec3::Zero();
  Vec3 force_pressure = Vec3::Zero();
  Vec3 force_viscous = Vec3::Zero();
  Vec3 moment = Vec3::Zero();
};

class ProjectionSolver {
 public:
  ProjectionSolver(FlowGrid grid, FlowParams params);
  ~ProjectionSolver();
  ProjectionSolver(ProjectionSolver&&) noexcept;
  ProjectionSolver& operator=(ProjectionSolver&&) noexcept;

  const FlowGrid& grid() const { return grid_; }
  const FlowParams& params() const { return params_; }
  const FlowState& state() const { return state_; }
  double dt() const { return dt_; }

  /// Sets u (and p, when given) from functions at time t0; boundary nodes get their
  /// boundary values. The scheme's mid-step pressure starts as p0(x, t0 − Δt/2).
  void initialise(const VectorField& u0, const ScalarField& p0 = {}, double t0 = 0.0);
  /// One time step. On FlowDivergence the state is left at the last good step.
  StepReport step();

  /// Divergence ∇·u on every node (boundary nodes with their one-sided stencils).
  VecX divergence() const;
  /// Loads on the parts that have surface nodes, in part order.
  std::vector<PartLoad> loads(const Vec3& about = Vec3::Zero()) const;
  /// Bytes held by the solver (grid, stencils, fields, pressure factorisation).
  std::size_t memory_bytes() const;

 private:
  struct Pressure;
  struct Momentum;
  void apply_velocity_boundary(std::array<VecX, 3>& u, double t) const;
  /// The same with the velocity rows' values given: g[b] for boundary_[b] (boundary_values).
  void apply_velocity_boundary(std::array<VecX, 3>& u, const std::vector<Vec3>& g) const;
  /// The velocity boundary_[b] has at t (InternalError for a zero-gradient node).
  Vec3 boundary_velocity(std::size_t b, double t) const;
  /// boundary_velocity(b, t) for every b (zero on zero-gradient rows): a step evaluates the
  /// conditions' callbacks once for its several boundary applications at t^{n+1}.
  std::vector<Vec3> boundary_values(double t) const;
  /// u ← u − G L⁻¹ D u with homogeneous boundary data, then the boundary values at t;
  /// returns the pressure iterations (FlowParams::project_initial).
  int project(std::array<VecX, 3>& u, double t);
  void convective(const std::array<VecX, 3>& u, std::array<VecX, 3>& out) const;
  /// −((u − u^g)·∇)u + ν∇²u (FlowParams::pressure_bc_viscous) on the velocity-boundary rows
  /// only, the data of the pressure's Neumann rows; zero elsewhere.
  void boundary_momentum_terms(const std::array<VecX, 3>& u, std::array<VecX, 3>& out) const;
  template <int Dim>
  void boundary_momentum_terms(const std::array<VecX, 3>& u, std::array<VecX, 3>& out) const;
  /// atol: the residual 2-norm at which the solves may stop early (FlowParams::momentum_forcing).
  /// g: boundary_values(t^{n+1}). v: u* = v + Δt ∇φ (gp = ∇φ), the solution v itself on
  /// the rows Momentum::raw marks and on zero-gradient rows.
  int solve_momentum(const std::array<VecX, 3>& ut, const std::array<VecX, 3>& base,
                     const std::array<VecX, 3>& gp, const std::vector<Vec3>& g, std::array<VecX, 3>& v, double atol);
  /// Whether this grid steps in incremental form, and τ of the relaxed form (0 when not relaxed).
  bool uses_incremental_form() const;
  double relaxation_time() const;
  [[noreturn]] void fail(const std::string& reason, const std::string& what, Index node) const;

  FlowGrid grid_;
  FlowParams params_;
  FlowState state_;
  FlowState previous_;
  FlowState previous2_;     ///< the step before previous_ (FlowParams::extrapolation_order 2)
  std::array<VecX, 3> ug_;  ///< node velocity u^g (zero on a fixed grid)
  bool have_previous_ = false;
  bool have_previous2_ = false;
  /// boundary_momentum_terms of the state at time bc_terms_t_, kept for the next step, where
  /// it is the older of the two terms extrapolated (used when previous_.t == bc_terms_t_).
  std::array<VecX, 3> bc_terms_last_;
  /// Buffers the boundary terms are computed into and extrapolated into (whole fields whose
  /// rows off dirichlet_ stay zero), kept so that a step does not allocate and zero them.
  std::array<VecX, 3> bc_terms_now_, bc_terms_old_, bc_terms_;
  mutable std::array<VecX, 3> bc_vorticity_;  ///< boundary_momentum_terms' scratch (rotational form)
  double bc_terms_t_ = std::numeric_limits<double>::quiet_NaN();
  /// D u of the state at time div_state_t_ (the end of the last step): the next step's D uⁿ.
  VecX div_state_;
  double div_state_t_ = std::numeric_limits<double>::quiet_NaN();
  double first_change_ = 0.0;  ///< the last step's first-iteration max|Δu| (velocity units)
  /// FlowParams::convergence_rate_steps: the contraction-rate estimate R and the step that
  /// last measured it (rate_step_ < 0: never).
  double rate_ = 1.0;
  long rate_step_ = -1;
  double domain_diagonal_ = 1.0;  ///< of the nodes' bounding box (FlowParams::pressure_forcing)
  double dt_ = 0.0;
  std::unique_ptr<Pressure> pressure_;
  std::unique_ptr<Momentum> momentum_;  ///< implicit STEP 1: pattern, matrix and solver, built once
  std::vector<Index> fluid_, boundary_, dirichlet_, gfd_fluid_;
  /// Rows whose values the stencils of gfd_fluid_ (the filter) and of dirichlet_ (the
  /// rotational viscous term) read: the sorted union of those rows' neighbours.
  std::vector<Index> filter_support_, dirichlet_support_;
  /// The rows filter_support_'s stencils read (where the filter sweeps need their field).
  std::vector<Index> filter_support2_;
  std::vector<double> filter_h4_;  ///< per gfd_fluid_ row: hᵢ⁴ (× h_min/hᵢ with gfd_filter_local_step)
  /// Per boundary_ row: its condition's kind (apply_velocity_boundary runs several times per
  /// iteration; the condition's type is a string).
  enum class BoundaryKind : char { no_slip, moving_wall, velocity, zero_gradient };
  std::vector<BoundaryKind> boundary_kind_;
};

}  // namespace flapfsi::flow
