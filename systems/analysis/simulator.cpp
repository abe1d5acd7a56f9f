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

#include "dac/systems/framework/diagram.h"
#include "dac/systems/framework/leaf_system.h"
#include "dac/systems/framework/state.h"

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

// One leaf of the simulated system, with the buffers its update events write into.
struct LeafRecord {
  const LeafSystem* system = nullptr;
  Context* context = nullptr;
  DiscreteValues next_discrete;
  State next_state;
  bool discrete_pending = false;
  bool state_pending = false;
};

struct PeriodicEvent {
  int leaf = 0;
  const EventDeclaration* event = nullptr;
  int64_t next_tick = 0;
  double next_time() const {
    return event->offset + static_cast<double>(next_tick) * event->period;
  }
};

struct SimpleEvent {
  int leaf = 0;
  const EventDeclaration* event = nullptr;
};

struct Witness {
  int leaf = 0;
  const WitnessDeclaration* witness = nullptr;
};

void CollectLeaves(const System& system, Context* context, std::vector<LeafRecord>* out) {
  if (!system.is_diagram()) {
    LeafRecord record;
    record.system = static_cast<const LeafSystem*>(&system);
    record.context = context;
    out->push_back(std::move(record));
    return;
  }
  const auto& diagram = static_cast<const Diagram&>(system);
  for (int i = 0; i < diagram.num_subsystems(); ++i) {
    CollectLeaves(diagram.get_subsystem(i), &context->get_mutable_subcontext(i), out);
  }
}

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
              "SUNDIALS before Simbody (DESIGN §4)");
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
  Simulator* owner = nullptr;
  Context* root = nullptr;
  std::vector<LeafRecord> leaves;
  std::vector<int> continuous_leaves;
  std::vector<PeriodicEvent> periodic;
  std::vector<SimpleEvent> per_step_updates;
  std::vector<SimpleEvent> per_step_publishes;
  std::vector<Witness> witnesses;
  std::vector<int> due;  // preallocated scratch: indices into `periodic`
  std::vector<int> touched;
  std::unique_ptr<OdeSolver> solver;
  std::function<MonitorResult(const Context&)> monitor;
  SimulatorStatistics stats;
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
      double* out = N_VGetArrayPointer(ydot);
      for (int index : self->continuous_leaves) {
        const LeafRecord& leaf = self->leaves[static_cast<size_t>(index)];
        const int start = leaf.context->continuous_state_offset();
        const int size = leaf.context->num_continuous_states();
        Eigen::Map<Eigen::VectorXd> derivatives(out + start, size);
        leaf.system->CalcTimeDerivatives(*leaf.context, derivatives);
        if (!derivatives.allFinite()) {
          int bad = 0;
          while (bad < size && std::isfinite(derivatives[bad])) ++bad;
          std::ostringstream os;
          os << "system '" << leaf.system->get_name() << "' returned a non-finite time derivative"
             << " (xdot[" << bad << "] = " << derivatives[bad] << ") at t = " << FormatTime(t);
          self->solver->callback_error = os.str();
          return -1;
        }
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
      for (size_t k = 0; k < self->witnesses.size(); ++k) {
        const Witness& w = self->witnesses[k];
        g[k] = w.witness->function(*self->leaves[static_cast<size_t>(w.leaf)].context);
      }
    } catch (...) {
      self->solver->callback_exception = std::current_exception();
      return -1;
    }
    return 0;
  }

  // --- events ------------------------------------------------------------------------------------
  void RunUnrestricted(int leaf_index, const EventDeclaration& event) {
    LeafRecord& leaf = leaves[static_cast<size_t>(leaf_index)];
    if (!leaf.state_pending) {
      leaf.context->CopyStateTo(&leaf.next_state);
      leaf.state_pending = true;
      touched.push_back(leaf_index);
    }
    event.unrestricted_update(*leaf.context, &leaf.next_state);
    ++stats.unrestricted_updates;
  }

  void RunDiscrete(int leaf_index, const EventDeclaration& event) {
    LeafRecord& leaf = leaves[static_cast<size_t>(leaf_index)];
    if (!leaf.discrete_pending) {
      auto& groups = leaf.next_discrete.groups();
      for (int g = 0; g < leaf.context->num_discrete_state_groups(); ++g) {
        groups[static_cast<size_t>(g)] = leaf.context->get_discrete_state(g);
      }
      leaf.discrete_pending = true;
      touched.push_back(leaf_index);
    }
    event.discrete_update(*leaf.context, &leaf.next_discrete);
    ++stats.discrete_updates;
  }

  void RunPublish(int leaf_index, const EventDeclaration& event) {
    event.publish(*leaves[static_cast<size_t>(leaf_index)].context);
    ++stats.publishes;
  }

  /// Applies the pending updates of every touched leaf. Returns true if anything changed.
  bool Commit() {
    const bool any = !touched.empty();
    for (int index : touched) {
      LeafRecord& leaf = leaves[static_cast<size_t>(index)];
      if (leaf.state_pending) {
        leaf.context->SetStateFrom(leaf.next_state);
        leaf.state_pending = false;
      }
      if (leaf.discrete_pending) {
        const auto& groups = leaf.next_discrete.groups();
        for (int g = 0; g < leaf.context->num_discrete_state_groups(); ++g) {
          leaf.context->get_mutable_discrete_state(g) = groups[static_cast<size_t>(g)];
        }
        leaf.discrete_pending = false;
      }
    }
    touched.clear();
    return any;
  }

  /// Runs the periodic events due at the current time.
  void HandleEventsNow() {
    const double t = root->get_time();
    const double tolerance = 1e-12 * std::max(1.0, std::abs(t));
    due.clear();
    for (size_t k = 0; k < periodic.size(); ++k) {
      if (periodic[k].next_time() <= t + tolerance) due.push_back(static_cast<int>(k));
    }
    for (int k : due) {
      const PeriodicEvent& e = periodic[static_cast<size_t>(k)];
      if (e.event->action == EventAction::kUnrestrictedUpdate) RunUnrestricted(e.leaf, *e.event);
    }
    if (Commit()) needs_reinit = true;
    for (int k : due) {
      const PeriodicEvent& e = periodic[static_cast<size_t>(k)];
      if (e.event->action == EventAction::kDiscreteUpdate) RunDiscrete(e.leaf, *e.event);
    }
    if (Commit()) needs_reinit = true;
    for (int k : due) {
      const PeriodicEvent& e = periodic[static_cast<size_t>(k)];
      if (e.event->action == EventAction::kPublish) RunPublish(e.leaf, *e.event);
    }
    for (int k : due) ++periodic[static_cast<size_t>(k)].next_tick;
  }

  /// Per-step updates, at the start of every step: unrestricted, then discrete.
  void RunPerStepUpdates() {
    if (per_step_updates.empty()) return;
    for (const SimpleEvent& e : per_step_updates) {
      if (e.event->action == EventAction::kUnrestrictedUpdate) RunUnrestricted(e.leaf, *e.event);
    }
    if (Commit()) needs_reinit = true;
    for (const SimpleEvent& e : per_step_updates) {
      if (e.event->action == EventAction::kDiscreteUpdate) RunDiscrete(e.leaf, *e.event);
    }
    if (Commit()) needs_reinit = true;
  }

  double NextEventTime() const {
    double next = std::numeric_limits<double>::infinity();
    for (const PeriodicEvent& e : periodic) next = std::min(next, e.next_time());
    return next;
  }

  void RunPerStepPublishes() {
    for (const SimpleEvent& e : per_step_publishes) RunPublish(e.leaf, *e.event);
  }

  void HandleWitnesses() {
    const int* info = solver->RootInfo();
    for (size_t k = 0; k < witnesses.size(); ++k) {
      if (info[k] == 0) continue;
      ++stats.root_crossings;
      const Witness& w = witnesses[k];
      const EventDeclaration& event = w.witness->event;
      switch (event.action) {
        case EventAction::kUnrestrictedUpdate:
          RunUnrestricted(w.leaf, event);
          break;
        case EventAction::kDiscreteUpdate:
          RunDiscrete(w.leaf, event);
          break;
        case EventAction::kPublish:
          break;
      }
    }
    Commit();
    for (size_t k = 0; k < witnesses.size(); ++k) {
      const EventDeclaration& event = witnesses[k].witness->event;
      if (info[k] != 0 && event.action == EventAction::kPublish)
        RunPublish(witnesses[k].leaf, event);
    }
    needs_reinit = true;  // the integrator stopped at the root; restart past it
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
  impl_->owner = this;
  impl_->root = context_.get();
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

const SimulatorStatistics& Simulator::get_statistics() const { return impl_->stats; }
bool Simulator::is_initialized() const { return impl_->initialized; }

void Simulator::Initialize() {
  const auto wall_start = Clock::now();
  Impl& s = *impl_;
  auto monitor = std::move(s.monitor);
  s = Impl{};
  s.monitor = std::move(monitor);
  s.owner = this;
  s.root = context_.get();
  CollectLeaves(system_, context_.get(), &s.leaves);

  for (size_t i = 0; i < s.leaves.size(); ++i) {
    LeafRecord& leaf = s.leaves[i];
    const int leaf_index = static_cast<int>(i);
    for (int p = 0; p < leaf.system->num_input_ports(); ++p) {
      if (!leaf.context->has_input_value(p)) {
        const InputPort& port = leaf.system->get_input_port(p);
        throw std::logic_error("Simulator::Initialize: " + port.description() + " (" +
                               port.type_description() +
                               ") has no value: fix the diagram input that feeds it");
      }
    }
    if (leaf.system->num_continuous_states() > 0) s.continuous_leaves.push_back(leaf_index);
    leaf.next_discrete.groups().resize(
        static_cast<size_t>(leaf.context->num_discrete_state_groups()));
    for (int g = 0; g < leaf.context->num_discrete_state_groups(); ++g) {
      leaf.next_discrete.groups()[static_cast<size_t>(g)] = leaf.context->get_discrete_state(g);
    }
    leaf.context->CopyStateTo(&leaf.next_state);  // allocate the buffers once
    const double t0 = context_->get_time();
    for (const EventDeclaration& e : leaf.system->events()) {
      switch (e.trigger) {
        case EventTrigger::kPeriodic: {
          PeriodicEvent pe{leaf_index, &e, 0};
          if (e.offset < t0) {
            pe.next_tick = static_cast<int64_t>(std::ceil((t0 - e.offset) / e.period - 1e-9));
          }
          while (pe.next_time() < t0 - 1e-12 * std::max(1.0, std::abs(t0))) ++pe.next_tick;
          s.periodic.push_back(pe);
          break;
        }
        case EventTrigger::kPerStep:
          (e.action == EventAction::kPublish ? s.per_step_publishes : s.per_step_updates)
              .push_back({leaf_index, &e});
          break;
        case EventTrigger::kInitialization:
        case EventTrigger::kWitness:
          break;
      }
    }
    for (const WitnessDeclaration& w : leaf.system->witnesses())
      s.witnesses.push_back({leaf_index, &w});
  }
  s.due.reserve(s.periodic.size());
  s.touched.reserve(2 * s.leaves.size() + 1);
  s.num_continuous = context_->num_continuous_states();

  // Initialization events: unrestricted, then discrete, then publish.
  for (size_t i = 0; i < s.leaves.size(); ++i) {
    for (const EventDeclaration& e : s.leaves[i].system->events()) {
      if (e.trigger == EventTrigger::kInitialization &&
          e.action == EventAction::kUnrestrictedUpdate) {
        s.RunUnrestricted(static_cast<int>(i), e);
      }
    }
  }
  s.Commit();
  for (size_t i = 0; i < s.leaves.size(); ++i) {
    for (const EventDeclaration& e : s.leaves[i].system->events()) {
      if (e.trigger == EventTrigger::kInitialization && e.action == EventAction::kDiscreteUpdate) {
        s.RunDiscrete(static_cast<int>(i), e);
      }
    }
  }
  s.Commit();
  for (size_t i = 0; i < s.leaves.size(); ++i) {
    for (const EventDeclaration& e : s.leaves[i].system->events()) {
      if (e.trigger == EventTrigger::kInitialization && e.action == EventAction::kPublish) {
        s.RunPublish(static_cast<int>(i), e);
      }
    }
  }

  if (s.num_continuous > 0) {
    s.solver =
        std::make_unique<OdeSolver>(config_, s.num_continuous, static_cast<int>(s.witnesses.size()),
                                    &s, &Impl::Rhs, &Impl::Roots, system_.get_name());
    std::vector<int> directions;
    for (const Witness& w : s.witnesses) {
      switch (w.witness->direction) {
        case WitnessDirection::kPositiveThenNonPositive:
          directions.push_back(-1);
          break;
        case WitnessDirection::kNegativeThenNonNegative:
          directions.push_back(1);
          break;
        case WitnessDirection::kCrossesZero:
          directions.push_back(0);
          break;
      }
    }
    s.solver->SetRootDirections(&directions);
  }
  s.needs_reinit = true;
  s.RunPerStepPublishes();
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
  auto last_progress = wall_start;
  bool printed_progress = false;
  SimulatorStatus status = SimulatorStatus::kReachedBoundaryTime;
  long steps_to_stop = 0;

  while (true) {
    s.HandleEventsNow();
    const double t = context.get_time();
    if (t >= boundary_time) break;
    s.RunPerStepUpdates();
    const double stop = std::min(s.NextEventTime(), boundary_time);

    if (s.solver) {
      if (s.needs_reinit) {
        s.solver->Reinitialize(t, context.get_continuous_state().data(), stop);
        ++s.stats.reinitializations;
        s.needs_reinit = false;
      }
      double reached = t;
      const OdeSolver::StepResult result = s.solver->Step(stop, &reached);
      if (result == OdeSolver::StepResult::kReachedStop) {
        reached = stop;  // exactly, for events
        steps_to_stop = 0;
      } else if (++steps_to_stop > config_.max_steps_between_events) {
        throw SimulationError("Simulator: integrating '" + system_.get_name() +
                              "' took more than " +
                              std::to_string(config_.max_steps_between_events) +
                              " steps from the last stop to t = " + FormatTime(reached) +
                              " without reaching t = " + FormatTime(stop) +
                              ": TOO_MUCH_WORK (loosen the tolerances or raise "
                              "max_steps_between_events)");
      }
      s.LoadState(reached, s.solver->state());
      ++s.stats.steps;
      if (result == OdeSolver::StepResult::kRoot) s.HandleWitnesses();
    } else {
      context.SetTime(stop);
      ++s.stats.steps;
    }

    s.RunPerStepPublishes();
    if (s.monitor && s.monitor(context) == MonitorResult::kTerminate) {
      status = SimulatorStatus::kReachedTermination;
      break;
    }
    if (config_.target_realtime_rate > 0) {
      const auto target =
          wall_start + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(
                           (context.get_time() - sim_start) / config_.target_realtime_rate));
      std::this_thread::sleep_until(target);
    }
    if (show_progress) {
      const auto now = Clock::now();
      if (now - wall_start > std::chrono::seconds(1) &&
          now - last_progress > std::chrono::milliseconds(250)) {
        last_progress = now;
        const double fraction =
            (context.get_time() - sim_start) / std::max(1e-300, boundary_time - sim_start);
        const int filled = static_cast<int>(40 * fraction);
        std::fprintf(stderr, "\r[%-40s] %5.1f%%  t = %.3f / %.3f s",
                     std::string(static_cast<size_t>(std::clamp(filled, 0, 40)), '#').c_str(),
                     100 * fraction, context.get_time(), boundary_time);
        printed_progress = true;
      }
    }
  }
  if (printed_progress) std::fprintf(stderr, "\n");
  s.stats.wall_time_s += std::chrono::duration<double>(Clock::now() - wall_start).count();
  return status;
}

}  // namespace dac::systems
