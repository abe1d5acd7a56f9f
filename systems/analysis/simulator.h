#pragma once
/// Simulator — advances a system's context through time.
///
/// Continuous state is integrated with SUNDIALS (CVODE BDF or Adams, or ARKODE explicit RK).
/// Events run through the framework's EventEngine (systems/framework/event_engine.h), the same
/// engine, with the same semantics, as the real-time executor's:
///   Initialize   opens the blocks' resources (System::OpenResources), runs the initialization
///                events, then the per-step publishes
///   each stop t  the periodic events due at t (unrestricted, commit; discrete, commit; publish);
///                then, unless t is the boundary time, the per-step updates, one integrator step
///                (never past the next event time, computed as offset + k·period from integer
///                tick counts, so there is no drift), the per-step publishes, the monitor
///   witnesses    crossings located by the integrator's root finding run their events there
/// Without continuous state a step jumps to the next event time. The integrator restarts after
/// any commit that changed state.
///
/// Errors: an integrator failure or a non-finite derivative throws SimulationError with the
/// time, the system's name and the integrator's flag name. An exception from an event callback
/// becomes a SimulationError naming the time and the event ("the periodic discrete update of
/// 'hold' (in 'loop')"), the original nested; the context keeps the state from before that
/// event's phase. An input without a value throws std::logic_error from Initialize.

#include <functional>
#include <memory>
#include <stdexcept>
#include <string>

#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/framework/context.h"
#include "dac/systems/framework/system.h"

namespace dac::systems {

class SimulationError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

enum class MonitorResult { kContinue, kTerminate };
enum class SimulatorStatus { kReachedBoundaryTime, kReachedTermination };

class Simulator {
 public:
  /// Simulates `system` (which must outlive the simulator). With no context, a default one.
  explicit Simulator(const System& system, std::unique_ptr<Context> context = nullptr,
                     SimulatorConfig config = {});
  ~Simulator();
  Simulator(const Simulator&) = delete;
  Simulator& operator=(const Simulator&) = delete;

  /// Runs initialization events and the initial per-step publishes; prepares the integrator.
  /// Called by the first AdvanceTo if not called before. Allocation happens here, not later.
  void Initialize();
  /// Advances to `boundary_time`, or until the monitor asks to stop.
  SimulatorStatus AdvanceTo(double boundary_time);

  /// Called after every step with the root context; kTerminate stops AdvanceTo.
  void set_monitor(std::function<MonitorResult(const Context&)> monitor);

  const Context& get_context() const { return *context_; }
  Context& get_mutable_context() { return *context_; }
  const System& get_system() const { return system_; }
  const SimulatorConfig& get_config() const { return config_; }
  /// Only before Initialize().
  void set_config(const SimulatorConfig& config);
  const SimulatorStatistics& get_statistics() const;
  bool is_initialized() const;

 private:
  struct Impl;
  const System& system_;
  std::unique_ptr<Context> context_;
  SimulatorConfig config_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dac::systems
