#include "dac/systems/analysis/simulator_config.h"

#include <cmath>
#include <sstream>

namespace dac::systems {

void SimulatorConfig::Validate() const {
  auto bad = [](const std::string& field, double value, const char* need) {
    std::ostringstream os;
    os << "SimulatorConfig." << field << " = " << value << ": " << need;
    throw std::invalid_argument(os.str());
  };
  if (!(relative_tolerance > 0) || !std::isfinite(relative_tolerance)) {
    bad("relative_tolerance", relative_tolerance, "must be finite and > 0");
  }
  if (!(absolute_tolerance > 0) || !std::isfinite(absolute_tolerance)) {
    bad("absolute_tolerance", absolute_tolerance, "must be finite and > 0");
  }
  if (!(max_step >= 0) || !std::isfinite(max_step)) {
    bad("max_step", max_step, "must be finite and >= 0 (0: no limit)");
  }
  if (explicit_rk_order != 0 && explicit_rk_order != 2 && explicit_rk_order != 3 &&
      explicit_rk_order != 4 && explicit_rk_order != 5 && explicit_rk_order != 6 &&
      explicit_rk_order != 8) {
    bad("explicit_rk_order", explicit_rk_order, "must be 0 (ARKODE's default), 2, 3, 4, 5, 6 or 8");
  }
  if (max_steps_between_events <= 0) {
    bad("max_steps_between_events", static_cast<double>(max_steps_between_events), "must be > 0");
  }
  if (!(target_realtime_rate >= 0) || !std::isfinite(target_realtime_rate)) {
    bad("target_realtime_rate", target_realtime_rate, "must be finite and >= 0 (0: unpaced)");
  }
}

SimulatorConfig StiffConfig() { return SimulatorConfig{}; }

SimulatorConfig NonStiffConfig() {
  SimulatorConfig config;
  config.integrator = IntegratorScheme::kCvodeAdams;
  config.nonlinear_solver = NonlinearSolverType::kFixedPoint;
  config.relative_tolerance = 1e-4;
  config.absolute_tolerance = 1e-7;
  config.reuse_step_size_after_reinit = true;
  return config;
}

std::string SimulatorStatistics::ToString() const {
  std::ostringstream os;
  os << "steps " << steps << ", rhs evaluations " << rhs_evaluations << ", discrete updates "
     << discrete_updates << ", unrestricted updates " << unrestricted_updates << ", publishes "
     << publishes << ", root crossings " << root_crossings << ", re-inits " << reinitializations
     << ", wall " << wall_time_s << " s";
  return os.str();
}

}  // namespace dac::systems
