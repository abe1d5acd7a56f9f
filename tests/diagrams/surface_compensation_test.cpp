// The latency-compensated fields (surface_compensation.h) in the scenarios: with a lagging sensor
// the uncompensated controller (the paper's eq. 17 on the last frame) lets the tool through the
// TRUE surface and the compensated one does not — the LWR phantom's tracked body
// (AddCompensatedField) and the planar phantom's deforming sampled row (AddCompensatedCloudField);
// the compensation is wired only when asked, and its bad configurations name the key.
#include "dac/diagrams/surface_compensation.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "dac/hardware/realtime/realtime_executor.h"
#include "dac/systems/analysis/simulator.h"
#include "dac/systems/constraints/clearance_sensor.h"
#include "dac/systems/control/implicit_function_task.h"
#include "support/allocation_counter.h"
#include "support/compensated_control.h"

namespace dac::diagrams {
namespace {

// The lowest signed clearance of the tool to the TRUE surface, sampled every 5 ms over the
// first `duration` s of a run.
double MinSignedClearance(const ExperimentDiagram& e, const systems::SimulatorConfig& sc,
                          double duration) {
  systems::Simulator sim(*e.diagram, nullptr, sc);
  sim.Initialize();
  const auto& tool = e.diagram->GetOutputPort("tool_position");
  const auto& truth = e.diagram->GetOutputPort("true_field");
  double lowest = std::numeric_limits<double>::infinity();
  for (double t = 0.005; t <= duration + 1e-9; t += 0.005) {
    sim.AdvanceTo(t);
    const auto& context = sim.get_context();
    const Eigen::VectorXd x = tool.Eval(context);
    const auto& field = truth.Eval<constraints::ImplicitField>(context);
    lowest =
        std::min(lowest, constraints::MeasureClearance(field, x, e.surface_normal).signed_distance);
  }
  return lowest;
}

// The flagship's first `duration` s (approach, engage near 4 s, push 2 cm into the surface).
double MinSignedClearance(const LwrPhantomConfig& config, double duration) {
  systems::SimulatorConfig sc = systems::NonStiffConfig();
  sc.explicit_rk_order = 3;
  sc.progress_bar = false;
  return MinSignedClearance(BuildLwrPhantom(config), sc, duration);
}

// The planar arm held on its phantom (the tool starts 3.5 cm above the row, r_min = 2.5 cm).
double MinSignedClearance(const PlanarUnknownMotionConfig& config, double duration) {
  systems::SimulatorConfig sc;
  sc.progress_bar = false;
  return MinSignedClearance(BuildPlanarUnknownMotion(config), sc, duration);
}

LwrPhantomConfig FastPhantomWithLaggingTracker() {
  LwrPhantomConfig c = LwrPhantomConfig::Default();
  c.actuator.amplitude = 0.02;  // 2 cm at 0.85 Hz: a peak speed of 0.107 m/s
  c.actuator.frequency_hz = 0.85;
  c.sensor.latency = 0.12;  // an ultrasound-like lag: 13 mm at the peak speed
  c.hand.spring.max_force = 30.0;
  return c;
}

TEST(SurfaceCompensation, HoldsTheToolOutsideTheTrueSurfaceWhereTheLastFrameDoesNot) {
  LwrPhantomConfig c = FastPhantomWithLaggingTracker();
  c.compensation.mode = CompensationMode::kOff;
  const double uncompensated = MinSignedClearance(c, 6.2);
  c.compensation.mode = CompensationMode::kAuto;  // on: the sensor has latency
  const double compensated = MinSignedClearance(c, 6.2);
  EXPECT_LT(uncompensated, 0.0);  // through the true surface (the study's failures)
  EXPECT_GT(compensated, 0.0);
  EXPECT_GT(compensated, uncompensated + 0.005);
}

TEST(SurfaceCompensation, IsWiredWhereTheSensorLagsOrWhenAskedAndTheOffRunIsThePapers) {
  LwrPhantomConfig c = LwrPhantomConfig::Default();  // the paper's tracker: no latency
  EXPECT_FALSE(BuildLwrPhantom(c).diagram->HasSubsystemNamed("predictor"));
  c.sensor.latency = 0.05;  // auto: on where the sensor lags
  ExperimentDiagram on = BuildLwrPhantom(c);
  EXPECT_TRUE(on.diagram->HasSubsystemNamed("predictor"));
  EXPECT_TRUE(on.diagram->HasSubsystemNamed("margin"));
  c.compensation.mode = CompensationMode::kOff;
  ExperimentDiagram off = BuildLwrPhantom(c);
  EXPECT_FALSE(off.diagram->HasSubsystemNamed("predictor"));
  EXPECT_FALSE(off.diagram->HasSubsystemNamed("margin"));
  c.sensor.latency = 0.0;
  c.compensation.mode = CompensationMode::kOn;
  EXPECT_TRUE(BuildLwrPhantom(c).diagram->HasSubsystemNamed("predictor"));
  c.predicted = true;  // known motion (eq. 15): nothing to compensate
  EXPECT_FALSE(BuildLwrPhantom(c).diagram->HasSubsystemNamed("predictor"));
}

TEST(SurfaceCompensation, BadConfigurationsNameTheKey) {
  LwrPhantomConfig c = LwrPhantomConfig::Default();
  c.sensor.latency = 0.05;
  c.sensor.point_dropout = 0.1;
  try {
    BuildLwrPhantom(c);
    ADD_FAILURE() << "point dropout with compensation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'sensor.point_dropout'"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("compensation.model"));
  }
  c = LwrPhantomConfig::Default();
  c.compensation.mode = CompensationMode::kOn;
  c.compensation.max_margin = 0.005;  // the threshold would sink below the disengage level
  try {
    BuildLwrPhantom(c);
    ADD_FAILURE() << "a margin beyond the field's levels was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("max_margin"));
  }
  CompensationConfig cc;
  EXPECT_THROW(SetCompensationModel("kalman", &cc), std::invalid_argument);
  SetCompensationModel("quasi_periodic", &cc);
  EXPECT_EQ(CompensationModelName(cc), "quasi_periodic");
  SetCompensationModel("off", &cc);
  EXPECT_EQ(CompensationModelName(cc), "off");
  SetCompensationModel("auto", &cc);
  EXPECT_EQ(CompensationModelName(cc), "auto");
}

PlanarUnknownMotionConfig PlanarWithLaggingSensor() {
  PlanarUnknownMotionConfig c = PlanarUnknownMotionConfig::Default();
  c.sensor.latency = 0.1;  // a depth camera's: 6 mm at the phantom's 6.3 cm/s
  return c;
}

TEST(CompensatedCloudField, HoldsThePlanarToolOnItsDeformingSurfaceWhereTheLastFrameDoesNot) {
  PlanarUnknownMotionConfig c = PlanarWithLaggingSensor();
  c.compensation.mode = CompensationMode::kOff;
  const double uncompensated = MinSignedClearance(c, 6.0);
  c.compensation.mode = CompensationMode::kAuto;  // on: the sensor has latency
  const double compensated = MinSignedClearance(c, 6.0);
  const double r_min = c.field.r_min;
  EXPECT_LT(uncompensated, 0.0);  // held on where the surface was, the tool goes through it
  // Held at r_min from the surface as it is now (its middle moves 2 cm, its rim 0.6 cm): within
  // a millimetre of r_min, never closer than r_min less the margin's reach and the 1 ms ticks.
  EXPECT_GT(compensated, r_min - 1e-3);
  EXPECT_LT(compensated, r_min + 1e-3);
}

TEST(CompensatedCloudField, ANoisySensorsNoiseIsTheFiltersMeasurementNoise) {
  // 2 mm of noise per coordinate: a filter that trusted each point to 10 µm fed the noise's
  // accelerations to eq. 15 and the integrator stalled at 0.39 s (TOO_MUCH_WORK).
  PlanarUnknownMotionConfig c = PlanarUnknownMotionConfig::Default();
  c.sensor.latency = 0.02;
  c.sensor.noise_sigma = 0.002;
  ExperimentDiagram e = BuildPlanarUnknownMotion(c);
  const auto& predictor = static_cast<const constraints::CloudMotionPredictor&>(
      e.diagram->GetSubsystemByName("predictor"));
  EXPECT_DOUBLE_EQ(predictor.options().filter.measurement_sigma,
                   std::hypot(c.compensation.predictor.filter.measurement_sigma, 0.002));
  EXPECT_GT(MinSignedClearance(c, 2.0), 0.0);
}

TEST(CompensatedCloudField, IsWiredWhereTheSensorLagsOrWhenAskedAndTheOffRunIsThePapers) {
  PlanarUnknownMotionConfig c = PlanarUnknownMotionConfig::Default();  // no latency
  ExperimentDiagram paper = BuildPlanarUnknownMotion(c);
  EXPECT_FALSE(paper.diagram->HasSubsystemNamed("predictor"));
  EXPECT_FALSE(paper.diagram->HasOutputPort("compensation_status"));
  c.sensor.latency = 0.05;
  ExperimentDiagram on = BuildPlanarUnknownMotion(c);
  EXPECT_TRUE(on.diagram->HasSubsystemNamed("predictor"));
  EXPECT_TRUE(on.diagram->HasSubsystemNamed("margin"));
  EXPECT_TRUE(on.diagram->HasOutputPort("compensation_status"));
  // The IF task runs eq. 15 on the prediction (its rates as feed-forward), or eq. 17 on it.
  const auto feed_forward = [](const ExperimentDiagram& e) {
    return static_cast<const control::ImplicitFunctionTask&>(
               e.diagram->GetSubsystemByName("implicit_function_task"))
        .law()
        .parameters()
        .use_feed_forward;
  };
  EXPECT_TRUE(feed_forward(on));
  EXPECT_FALSE(feed_forward(paper));
  c.compensation.feed_forward = false;
  EXPECT_FALSE(feed_forward(BuildPlanarUnknownMotion(c)));
  c.compensation.mode = CompensationMode::kOff;
  EXPECT_FALSE(BuildPlanarUnknownMotion(c).diagram->HasSubsystemNamed("predictor"));
  c.sensor.point_dropout = 0.2;  // fine without compensation
  EXPECT_NO_THROW(BuildPlanarUnknownMotion(c));
  c.compensation.mode = CompensationMode::kAuto;
  try {
    BuildPlanarUnknownMotion(c);
    ADD_FAILURE() << "point dropout with compensation was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("planar_unknown_motion"));
    EXPECT_THAT(e.what(), ::testing::HasSubstr("'sensor.point_dropout'"));
  }
}

TEST(SurfaceCompensation, RealtimeTicksWithThePredictorAllocateNothing) {
  // The deploy's tick with the compensation: tracker frames every 25 ticks (each a fit and a
  // filter update), the prediction, the margin and the moved field at every tick.
  auto diagram = test_support::ControlDiagram(/*compensated=*/true);
  hardware::RealtimeExecutorConfig config;
  config.tick_source = hardware::TickSource::kExternal;
  config.realtime = hardware::RealtimeConfig::kIgnore;
  hardware::RealtimeExecutor executor(*diagram, nullptr, config);
  executor.Initialize();
  executor.Run(0.5);  // the first frames and lazy buffers
  const auto& predictor = static_cast<const constraints::SurfaceMotionPredictor&>(
      diagram->GetSubsystemByName("predictor"));
  const long allocations =
      test_support::CountAllocations([&] { executor.Run(10.5); });  // 10.5 s more
  const auto& state =
      predictor.GetState(diagram->GetSubsystemContext(predictor, executor.get_context()));
  EXPECT_EQ(executor.statistics().ticks, 11'000);  // 0.5 s, then 10.5 s, of 1 ms ticks
  EXPECT_GE(state.frames.accepted, 400);           // 40 Hz frames for 10 s went through the filter
  EXPECT_EQ(allocations, 0) << allocations << " allocations over 10^4 ticks";
}

}  // namespace
}  // namespace dac::diagrams
