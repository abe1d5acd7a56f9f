#include "dac/systems/analysis/simulator.h"

#include <arkode/arkode_erkstep.h>
#include <cvode/cvode.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <limits>
#include <sstream>
#include <thread>
#include <vector>

#include "dac/systems/framework/event_engine.h"

namespace dac::systems {

namespace {

using Clock = std::chrono::steady_clock;

/// The step-to-step growth CVODE allows itself by default (eta_max_gs = 10); a restart with
/// reuse_step_size_after_reinit may try up to this multiple of the last step.
constexpr double kMaxStepGrowthAfterReinit = 10.0;

std::string FormatTime(double t) {
  std::ostringstream os;
  os.precision(9);
  os << t;
  return os.str();
}

// Sleeps until the wall clock is `elapsed` simulated seconds at `rate` past `wall_start`.
void SleepToRealtimeRate(Clock::time_point wall_start, double elapsed, double rate) {
  const auto target = wall_start + std::chrono::duration_cast<Clock::duration>(
                                       std::chrono::duration<double>(elapsed / rate));
  std::this_thread::sleep_until(target);
}

// AdvanceTo's progress bar on stderr: after its first second, at most every 250 ms.
class ProgressBar {
 public:
  ProgressBar(Clock::time_point wall_start, double sim_start, double boundary_time)
      : wall_start_(wall_start),
        last_(wall_start),
        sim_start_(sim_start),
        boundary_time_(boundary_time) {}

  void Update(double t) {
    const auto now = Clock::now();
    if (now - wall_start_ > std::chrono::seconds(1) &&
        now - last_ > std::chrono::milliseconds(250)) {
      last_ = now;
      const double fraction = (t - sim_start_) / std::max(1e-300, boundary_time_ - sim_start_);
      const int filled = static_cast<int>(40 * fraction);
      std::fprintf(stderr, "\r[%-40s] %5.1f%%  t = %.3f / %.3f s",
                   std::string(static_cast<size_t>(std::clamp(filled, 0, 40)), '#').c_str(),
                   100 * fraction, t, boundary_time_);
      printed_ = true;
    }
  }

  // Ends the bar's line, if it printed one.
  void Finish() const {
    if (printed_) std::fprintf(stderr, "\n");
  }

 private:
  Clock::time_point wall_start_, last_;
  double sim_start_, boundary_time_;
  bool printed_ = false;
};

}  // namespace

/// The SUNDIALS side: one of CVODE or ARKODE ERKStep behind the same few calls.
class OdeSolver {
 public:
  enum class StepResult { kStepped, kReachedStop, kRoot };

  OdeSolver(const SimulatorConfig& config, int n, int num_witnesses, void* user_data, CVRhsFn rhs,
            CVRootFn roots, const std::string& system_name)
      : config_(config), n_(n), system_name_(system_name) {
    if (SUNContext_Create(nullptr, &sunctx_) != 0) Fail("SUNContext_Create", -1, 0.0);
    y_ = N_VNew_Serial(n, sunctx_);
    if (y_ == nullptr) Fail("N_VNew_Serial", -1, 0.0);
    rhs_ = rhs;
    erk_ = config.integrator == IntegratorScheme::kArkodeExplicitRk;
    if (erk_) {
      mem_ = ERKStepCreate(rhs, 0.0, y_, sunctx_);
      if (mem_ == nullptr) Fail("ERKStepCreate", -1, 0.0);
      Check(ERKStepSetUserData(mem_, user_data), "ERKStepSetUserData", 0.0);
      Check(ERKStepSetErrHandlerFn(mem_, &OdeSolver::ErrorHandler, this), "ERKStepSetErrHandlerFn",
            0.0);
      Check(ERKStepSStolerances(mem_, config.relative_tolerance, config.absolute_tolerance),
            "ERKStepSStolerances", 0.0);
      Check(ERKStepSetMaxNumSteps(mem_, config.max_steps_between_events), "ERKStepSetMaxNumSteps",
            0.0);
      if (config.max_step > 0)
        Check(ERKStepSetMaxStep(mem_, config.max_step), "ERKStepSetMaxStep", 0.0);
      if (config.explicit_rk_order != 0)
        Check(ERKStepSetOrder(mem_, config.explicit_rk_order), "ERKStepSetOrder", 0.0);
      if (num_witnesses > 0)
        Check(ERKStepRootInit(mem_, num_witnesses, roots), "ERKStepRootInit", 0.0);
    } else {
      const int lmm = config.integrator == IntegratorScheme::kCvodeBdf ? CV_BDF : CV_ADAMS;
      mem_ = CVodeCreate(lmm, sunctx_);
      if (mem_ == nullptr) Fail("CVodeCreate", -1, 0.0);
      Check(CVodeInit(mem_, rhs, 0.0, y_), "CVodeInit", 0.0);
      Check(CVodeSetUserData(mem_, user_data), "CVodeSetUserData", 0.0);
      Check(CVodeSetErrHandlerFn(mem_, &OdeSolver::ErrorHandler, this), "CVodeSetErrHandlerFn",
            0.0);
      Check(CVodeSStolerances(mem_, config.relative_tolerance, config.absolute_tolerance),
            "CVodeSStolerances", 0.0);
      Check(CVodeSetMaxNumSteps(mem_, config.max_steps_between_events), "CVodeSetMaxNumSteps", 0.0);
      if (config.max_step > 0)
        Check(CVodeSetMaxStep(mem_, config.max_step), "CVodeSetMaxStep", 0.0);
      if (config.nonlinear_solver == NonlinearSolverType::kNewton) {
        matrix_ = SUNDenseMatrix(n, n, sunctx_);
        linear_solver_ = SUNLinSol_Dense(y_, matrix_, sunctx_);
        if (matrix_ == nullptr || linear_solver_ == nullptr) {
          throw SimulationError(
              "Simulator: SUNLinSol_Dense returned NULL. If the program also links Simbody, "
              "its libSimTKmath's copies of SUNDIALS' N_V* symbols were bound first: link "
              "SUNDIALS before Simbody (systems/README.md)");
        }
        Check(CVodeSetLinearSolver(mem_, linear_solver_, matrix_), "CVodeSetLinearSolver", 0.0);
      } else {
        nonlinear_solver_ = SUNNonlinSol_FixedPoint(y_, 0, sunctx_);
        if (nonlinear_solver_ == nullptr) Fail("SUNNonlinSol_FixedPoint", -1, 0.0);
        Check(CVodeSetNonlinearSolver(mem_, nonlinear_solver_), "CVodeSetNonlinearSolver", 0.0);
      }
      if (num_witnesses > 0) Check(CVodeRootInit(mem_, num_witnesses, roots), "CVodeRootInit", 0.0);
    }
    root_info_.assign(static_cast<size_t>(std::max(num_witnesses, 1)), 0);
  }

  ~OdeSolver() {
    if (mem_ != nullptr) {
      if (erk_) {
        ERKStepFree(&mem_);
      } else {
        CVodeFree(&mem_);
      }
    }
    if (linear_solver_ != nullptr) SUNLinSolFree(linear_solver_);
    if (nonlinear_solver_ != nullptr) SUNNonlinSolFree(nonlinear_solver_);
    if (matrix_ != nullptr) SUNMatDestroy(matrix_);
    if (y_ != nullptr) N_VDestroy(y_);
    if (sunctx_ != nullptr) SUNContext_Free(&sunctx_);
  }

  void SetRootDirections(std::vector<int>* directions) {
    if (directions->empty()) return;
    if (erk_) {
      Check(ERKStepSetRootDirection(mem_, directions->data()), "ERKStepSetRootDirection", 0.0);
    } else {
      Check(CVodeSetRootDirection(mem_, directions->data()), "CVodeSetRootDirection", 0.0);
    }
  }

  /// Restarts from (t, y): after a discontinuity (an event changed state or inputs). `next_stop`
  /// is where the integrator will have to stop next (the next event or the boundary time).
  void Reinitialize(double t, const double* y, double next_stop) {
    double h = 0.0;
    if (started_) {
      if (erk_) {
        ERKStepGetLastStep(mem_, &h);
      } else {
        CVodeGetLastStep(mem_, &h);
      }
    }
    std::copy(y, y + n_, N_VGetArrayPointer(y_));
    if (erk_) {
      Check(ERKStepReInit(mem_, rhs_, t, y_), "ERKStepReInit", t);
    } else {
      Check(CVodeReInit(mem_, t, y_), "CVodeReInit", t);
    }
    if (config_.reuse_step_size_after_reinit && h > 0) {
      // The last step, allowed to grow as the integrator itself would let it from one step to
      // the next (x10), up to the next stop. Not the last step alone: a step cut short by a stop
      // (half a tick) would then be repeated at every restart, never growing back to the tick.
      h = std::min(kMaxStepGrowthAfterReinit * h, next_stop - t);
      if (h > 0) {
        if (erk_) {
          Check(ERKStepSetInitStep(mem_, h), "ERKStepSetInitStep", t);
        } else {
          Check(CVodeSetInitStep(mem_, h), "CVodeSetInitStep", t);
        }
      }
    }
    started_ = true;
  }

  /// One internal step, never past `stop_time`. Writes the reached time and state.
  StepResult Step(double stop_time, double* t_reached) {
    int flag = 0;
    if (erk_) {
      Check(ERKStepSetStopTime(mem_, stop_time), "ERKStepSetStopTime", stop_time);
      flag = ERKStepEvolve(mem_, stop_time, y_, t_reached, ARK_ONE_STEP);
    } else {
      Check(CVodeSetStopTime(mem_, stop_time), "CVodeSetStopTime", stop_time);
      flag = CVode(mem_, stop_time, y_, t_reached, CV_ONE_STEP);
    }
    // A failed callback is fatal even if the integrator chose to retry with a smaller step.
    if (flag < 0 || callback_exception || !callback_error.empty()) {
      Fail(erk_ ? "ERKStepEvolve" : "CVode", flag < 0 ? flag : -8, *t_reached);
    }
    // The ARK and CV return codes share their values (ROOT 2, TSTOP 1, SUCCESS 0).
    if (flag == CV_ROOT_RETURN) return StepResult::kRoot;
    if (flag == CV_TSTOP_RETURN || *t_reached >= stop_time) return StepResult::kReachedStop;
    return StepResult::kStepped;
  }

  const int* RootInfo() {
    if (erk_) {
      ERKStepGetRootInfo(mem_, root_info_.data());
    } else {
      CVodeGetRootInfo(mem_, root_info_.data());
    }
    return root_info_.data();
  }

  const double* state() const { return N_VGetArrayPointer(y_); }

  /// Set by the RHS or root callbacks when they fail, to explain the integrator's flag.
  std::string callback_error;
  std::exception_ptr callback_exception;

 private:
  static void ErrorHandler(int, const char* module, const char* function, char* message,
                           void* data) {
    auto* self = static_cast<OdeSolver*>(data);
    self->last_message_ = std::string(module) + "::" + function + ": " + message;
  }

  void Check(int flag, const char* call, double t) {
    if (flag < 0) Fail(call, flag, t);
  }

  [[noreturn]] void Fail(const char* call, int flag, double t) {
    if (callback_exception) {
      std::exception_ptr inner = callback_exception;
      callback_exception = nullptr;
      try {
        std::rethrow_exception(inner);
      } catch (const std::exception& e) {
        throw SimulationError("Simulator: at t = " + FormatTime(t) + " while integrating '" +
                              system_name_ + "': " + e.what());
      }
    }
    std::string name = "?";
    char* flag_name = erk_ ? ERKStepGetReturnFlagName(flag) : CVodeGetReturnFlagName(flag);
    if (flag_name != nullptr) {
      name = flag_name;
      std::free(flag_name);
    }
    std::string message = "Simulator: " + std::string(erk_ ? "ARKODE" : "CVODE") + " " + call +
                          " failed at t = " + FormatTime(t) + " integrating '" + system_name_ +
                          "': " + name + " (flag " + std::to_string(flag) + ")";
    if (!callback_error.empty()) message += "; " + callback_error;
    if (!last_message_.empty()) message += "; " + last_message_;
    throw SimulationError(message);
  }

  SimulatorConfig config_;
  int n_;
  std::string system_name_;
  SUNContext sunctx_ = nullptr;
  N_Vector y_ = nullptr;
  SUNMatrix matrix_ = nullptr;
  SUNLinearSolver linear_solver_ = nullptr;
  SUNNonlinearSolver nonlinear_solver_ = nullptr;
  void* mem_ = nullptr;
  CVRhsFn rhs_ = nullptr;
  bool erk_ = false;
  bool started_ = false;
  std::vector<int> root_info_;
  std::string last_message_;
};

struct Simulator::Impl {
  Context* root = nullptr;
  const System* system = nullptr;
  std::unique_ptr<EventEngine> engine;
  std::unique_ptr<OdeSolver> solver;
  std::function<MonitorResult(const Context&)> monitor;
  SimulatorStatistics stats;
  std::vector<int> witness_directions;
  bool initialized = false;
  bool needs_reinit = true;
  int num_continuous = 0;

  // --- SUNDIALS callbacks ------------------------------------------------------------------------
  void LoadState(double t, const double* y) {
    root->SetTime(t);
    if (num_continuous > 0) {
      auto xc = root->get_mutable_continuous_state();
      std::copy(y, y + num_continuous, xc.data());
    }
  }

  static int Rhs(double t, N_Vector y, N_Vector ydot, void* data) {
    auto* self = static_cast<Impl*>(data);
    ++self->stats.rhs_evaluations;
    try {
      self->LoadState(t, N_VGetArrayPointer(y));
      Eigen::Map<Eigen::VectorXd> derivatives(N_VGetArrayPointer(ydot), self->num_continuous);
      self->system->CalcTimeDerivatives(*self->root, derivatives);
      if (!derivatives.allFinite()) {
        int bad = 0;
        while (bad < self->num_continuous && std::isfinite(derivatives[bad])) ++bad;
        const System* leaf = self->engine->LeafOfContinuousState(bad);
        std::ostringstream os;
        os << "system '" << (leaf != nullptr ? leaf->get_name() : self->system->get_name())
           << "' returned a non-finite time derivative (xdot[" << bad << "] = " << derivatives[bad]
           << ") at t = " << FormatTime(t);
        self->solver->callback_error = os.str();
        return -1;
      }
    } catch (...) {
      self->solver->callback_exception = std::current_exception();
      return -1;
    }
    return 0;
  }

  static int Roots(double t, N_Vector y, double* g, void* data) {
    auto* self = static_cast<Impl*>(data);
    try {
      self->LoadState(t, N_VGetArrayPointer(y));
      for (int k = 0; k < self->engine->num_witnesses(); ++k)
        g[k] = self->engine->EvaluateWitness(k);
    } catch (...) {
      self->solver->callback_exception = std::current_exception();
      return -1;
    }
    return 0;
  }

  /// One integrator step from t toward stop (restarted first when needs_reinit), the context
  /// loaded at the point reached and the witnesses' events run at a root; too many steps
  /// without reaching a stop is TOO_MUCH_WORK, naming `simulated`.
  void IntegrateStep(double t, double stop, const System& simulated, long max_steps,
                     long& steps_to_stop) {
    if (needs_reinit) {
      solver->Reinitialize(t, root->get_continuous_state().data(), stop);
      ++stats.reinitializations;
      needs_reinit = false;
    }
    double reached = t;
    const OdeSolver::StepResult result = solver->Step(stop, &reached);
    if (result == OdeSolver::StepResult::kReachedStop) {
      reached = stop;  // exactly, for events
      steps_to_stop = 0;
    } else if (++steps_to_stop > max_steps) {
      throw SimulationError("Simulator: integrating '" + simulated.get_name() +
                            "' took more than " + std::to_string(max_steps) +
                            " steps from the last stop to t = " + FormatTime(reached) +
                            " without reaching t = " + FormatTime(stop) +
                            ": TOO_MUCH_WORK (loosen the tolerances or raise "
                            "max_steps_between_events)");
    }
    LoadState(reached, solver->state());
    ++stats.steps;
    if (result == OdeSolver::StepResult::kRoot) {
      const int* triggered = solver->RootInfo();
      for (int k = 0; k < engine->num_witnesses(); ++k) stats.root_crossings += triggered[k] != 0;
      RunEvents([&] { engine->RunWitnessEvents(triggered); });
      needs_reinit = true;  // the integrator stopped at the root; restart past it
    }
  }

  /// Runs one of the engine's phases; an exception from a callback becomes a SimulationError
  /// naming the event (the original nested), with the context at the state from before it.
  template <class Phase>
  void RunEvents(Phase phase) {
    try {
      phase();
    } catch (...) {
      const std::string where = engine->DescribeActiveEvent();
      if (where.empty()) throw;  // not from a callback
      const std::string what = CurrentExceptionMessage();
      std::throw_with_nested(SimulationError("Simulator: at t = " + FormatTime(root->get_time()) +
                                             " s, " + where + " threw: " + what));
    }
    if (engine->TakeStateChanged()) needs_reinit = true;
  }
};

Simulator::Simulator(const System& system, std::unique_ptr<Context> context, SimulatorConfig config)
    : system_(system),
      context_(context ? std::move(context) : system.CreateDefaultContext()),
      config_(config),
      impl_(std::make_unique<Impl>()) {
  if (&context_->system() != &system_) {
    throw std::invalid_argument("Simulator: the context given is of '" +
                                context_->system().get_name() + "', not of '" + system_.get_name() +
                                "'");
  }
  config_.Validate();
  impl_->root = context_.get();
  impl_->system = &system_;
}

Simulator::~Simulator() = default;

void Simulator::set_monitor(std::function<MonitorResult(const Context&)> monitor) {
  impl_->monitor = std::move(monitor);
}

void Simulator::set_config(const SimulatorConfig& config) {
  if (impl_->initialized) {
    throw std::logic_error("Simulator::set_config: the simulator is already initialized");
  }
  config.Validate();
  config_ = config;
}

const SimulatorStatistics& Simulator::get_statistics() const {
  if (impl_->engine) {
    const EventStatistics& events = impl_->engine->statistics();
    impl_->stats.unrestricted_updates = events.unrestricted_updates;
    impl_->stats.discrete_updates = events.discrete_updates;
    impl_->stats.publishes = events.publishes;
  }
  return impl_->stats;
}
bool Simulator::is_initialized() const { return impl_->initialized; }

void Simulator::Initialize() {
  const auto wall_start = Clock::now();
  Impl& s = *impl_;
  auto monitor = std::move(s.monitor);
  s = Impl{};
  s.monitor = std::move(monitor);
  s.root = context_.get();
  s.system = &system_;
  try {
    system_.ThrowIfAnyInputMissing(*context_);
  } catch (const std::logic_error& e) {
    throw std::logic_error(std::string("Simulator::Initialize: ") + e.what());
  }
  s.engine = std::make_unique<EventEngine>(system_, context_.get());
  s.num_continuous = context_->num_continuous_states();
  system_.OpenResources(context_.get());
  s.RunEvents([&] { s.engine->RunInitializationEvents(); });

  if (s.num_continuous > 0) {
    const int num_witnesses = s.engine->num_witnesses();
    s.solver = std::make_unique<OdeSolver>(config_, s.num_continuous, num_witnesses, &s, &Impl::Rhs,
                                           &Impl::Roots, system_.get_name());
    for (int k = 0; k < num_witnesses; ++k) {
      switch (s.engine->witness(k).direction) {
        case WitnessDirection::kPositiveThenNonPositive:
          s.witness_directions.push_back(-1);
          break;
        case WitnessDirection::kNegativeThenNonNegative:
          s.witness_directions.push_back(1);
          break;
        case WitnessDirection::kCrossesZero:
          s.witness_directions.push_back(0);
          break;
      }
    }
    s.solver->SetRootDirections(&s.witness_directions);
  }
  s.needs_reinit = true;
  s.RunEvents([&] { s.engine->RunPerStepPublishes(); });
  s.initialized = true;
  s.stats.wall_time_s += std::chrono::duration<double>(Clock::now() - wall_start).count();
}

SimulatorStatus Simulator::AdvanceTo(double boundary_time) {
  if (!impl_->initialized) Initialize();
  Impl& s = *impl_;
  Context& context = *context_;
  if (!std::isfinite(boundary_time) || boundary_time < context.get_time()) {
    throw std::invalid_argument("Simulator::AdvanceTo(" + FormatTime(boundary_time) +
                                "): the time must be finite and not before the context's time " +
                                FormatTime(context.get_time()));
  }
  const auto wall_start = Clock::now();
  const double sim_start = context.get_time();
  const bool show_progress = config_.progress_bar && isatty(fileno(stderr)) != 0;
  ProgressBar progress(wall_start, sim_start, boundary_time);
  SimulatorStatus status = SimulatorStatus::kReachedBoundaryTime;
  long steps_to_stop = 0;

  EventEngine& engine = *s.engine;
  while (true) {
    s.RunEvents([&] { engine.RunPeriodicEventsDue(); });
    const double t = context.get_time();
    if (t >= boundary_time) break;
    s.RunEvents([&] { engine.RunPerStepUpdates(); });
    // An event time that is the boundary up to rounding (offset + k·period can land an ulp
    // below it) is the boundary: its events then run there, and no extra tiny step is taken.
    const double next_event = engine.NextPeriodicEventTime();
    const double stop = next_event < boundary_time - 1e-12 * std::max(1.0, std::abs(boundary_time))
                            ? next_event
                            : boundary_time;

    if (s.solver) {
      s.IntegrateStep(t, stop, system_, config_.max_steps_between_events, steps_to_stop);
    } else {
      context.SetTime(stop);
      ++s.stats.steps;
    }

    s.RunEvents([&] { engine.RunPerStepPublishes(); });
    if (s.monitor && s.monitor(context) == MonitorResult::kTerminate) {
      status = SimulatorStatus::kReachedTermination;
      break;
    }
    if (config_.target_realtime_rate > 0) {
      SleepToRealtimeRate(wall_start, context.get_time() - sim_start, config_.target_realtime_rate);
    }
    if (show_progress) progress.Update(context.get_time());
  }
  progress.Finish();
  s.stats.wall_time_s += std::chrono::duration<double>(Clock::now() - wall_start).count();
  return status;
}

}  // namespace dac::systems
