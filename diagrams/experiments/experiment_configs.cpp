#include "dac/diagrams/experiments/experiment_configs.h"

namespace dac::experiments {

systems::SimulatorConfig SimulatorConfigFor(RunIntegrator integrator, double relative_tolerance) {
  systems::SimulatorConfig config = systems::NonStiffConfig();
  config.relative_tolerance = relative_tolerance;
  switch (integrator) {
    case RunIntegrator::kAdams:
      return config;
    case RunIntegrator::kRk3:
      config.explicit_rk_order = 3;
      break;
    case RunIntegrator::kRk4:
      config.explicit_rk_order = 4;
      break;
    case RunIntegrator::kRk5:
      config.explicit_rk_order = 5;
      break;
  }
  config.integrator = systems::IntegratorScheme::kArkodeExplicitRk;
  return config;
}

PlanarUnknownExampleConfig PlanarUnknownExampleConfig::Default() {
  PlanarUnknownExampleConfig c;
  c.run.duration = 15.0;
  c.run.log_period = 0.0025;                          // 10 rows per 40 Hz sensor period
  c.run.snapshot_times = Eigen::Vector2d(2.5, 12.5);  // Fig. 2
  c.run.grid_lower = Eigen::Vector3d(0.0, -0.45, 0.0);
  c.run.grid_upper = Eigen::Vector3d(1.05, 0.15, 0.0);
  c.run.grid_counts = Eigen::Vector3d(211, 121, 1);
  return c;
}

PlanarKnownExampleConfig PlanarKnownExampleConfig::Default() {
  PlanarKnownExampleConfig c;
  c.run.duration = 10.0;
  c.run.log_period = 0.005;
  c.run.snapshot_times = Eigen::Vector2d(2.5, 7.5);  // Fig. 4
  c.run.grid_lower = Eigen::Vector3d(0.0, -0.45, 0.0);
  c.run.grid_upper = Eigen::Vector3d(1.05, 0.15, 0.0);
  c.run.grid_counts = Eigen::Vector3d(211, 121, 1);
  return c;
}

LwrPhantomExampleConfig LwrPhantomExampleConfig::Default() {
  LwrPhantomExampleConfig c;
  c.run.duration = 30.0;
  c.run.log_period = 0.01;
  c.run.snapshot_times = Eigen::Vector2d(2.0, 15.0);
  const Eigen::Vector3d centre = c.scenario.phantom.centre;
  c.run.grid_lower = centre + Eigen::Vector3d(-0.06, -0.06, -0.02);
  c.run.grid_upper = centre + Eigen::Vector3d(0.06, 0.06, 0.05);
  c.run.grid_counts = Eigen::Vector3d(49, 49, 71);
  return c;
}

}  // namespace dac::experiments
