#pragma once
/// SimulatorConfig and SimulatorStatistics — how the Simulator integrates, and what it counted.

#include <cstdint>
#include <stdexcept>
#include <string>

namespace dac::systems {

enum class IntegratorScheme {
  kCvodeBdf,          ///< CVODE, variable-order BDF: stiff systems
  kCvodeAdams,        ///< CVODE, variable-order Adams–Moulton: smooth non-stiff systems
  kArkodeExplicitRk,  ///< ARKODE ERKStep, adaptive explicit Runge–Kutta: non-stiff, cheap restarts
};

enum class NonlinearSolverType {
  kNewton,  ///< dense direct linear solver, finite-difference Jacobian (recomputed after re-init)
  kFixedPoint,  ///< no Jacobian: the cheap choice for multibody plants at a 1 kHz event rate
};

struct SimulatorConfig {
  IntegratorScheme integrator = IntegratorScheme::kCvodeBdf;
  NonlinearSolverType nonlinear_solver = NonlinearSolverType::kNewton;  ///< CVODE only
  double relative_tolerance = 1e-6;
  double absolute_tolerance = 1e-8;
  double max_step = 0.0;  ///< 0: no limit
  /// ARKODE ERKStep only: the order of the explicit Runge–Kutta method (2, 3, 4, 5, 6 or 8:
  /// ARKODE's default table of that order); 0: ARKODE's default order (4). Under a 1 kHz event
  /// rate every tick restarts the integrator, and a low-order method with few stages (3: 4-stage
  /// Bogacki–Shampine) is then often the cheapest that still takes one step per tick.
  int explicit_rk_order = 0;
  /// Guard against a run that makes no progress (e.g. Zeno behaviour): at most this many steps
  /// between two stops (events or the boundary time).
  long max_steps_between_events = 10000000;
  /// After each re-initialisation try the last step size, grown by up to 10x and capped at the
  /// next stop, instead of the integrator's own estimate; the error test still accepts or
  /// shrinks it. Saves the estimate's work at frequent events with loose tolerances
  /// (NonStiffConfig: one step per 1 kHz tick where the tolerance allows it, instead of two half
  /// steps); at tight tolerances the restart (order 1) may need a much smaller step, so it is
  /// off by default.
  bool reuse_step_size_after_reinit = false;
  /// Sim-time per wall-time second to pace to (1 = real time); 0 runs as fast as it can.
  double target_realtime_rate = 0.0;
  /// A progress bar on stderr, only when stderr is a terminal and a run lasts over a second.
  bool progress_bar = true;

  /// Throws std::invalid_argument naming the first bad field.
  void Validate() const;
};

/// Simple presets: stiff (BDF + Newton) and the non-stiff path multibody plants need
/// (systems/README.md).
SimulatorConfig StiffConfig();
SimulatorConfig NonStiffConfig();

struct SimulatorStatistics {
  int64_t steps = 0;  ///< integrator steps (or event-to-event jumps without xc)
  int64_t rhs_evaluations = 0;
  int64_t discrete_updates = 0;
  int64_t unrestricted_updates = 0;
  int64_t publishes = 0;
  int64_t root_crossings = 0;  ///< witness crossings located
  int64_t reinitializations = 0;
  double wall_time_s = 0.0;  ///< spent in Initialize and AdvanceTo
  std::string ToString() const;
};

}  // namespace dac::systems
