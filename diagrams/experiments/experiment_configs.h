#pragma once
/// The three experiment examples' configs (what --config FILE sets) and their field lists: every
/// parameter of each scenario, with its physical range. One list per struct serves ConfigReader
/// (file → struct, rejecting unknown keys, wrong types and meaningless values, naming the key)
/// and ConfigWriter (struct → DIR/<name>.config.json, the effective config of a run).
///
/// Layout (JSON or YAML; every key optional, defaults = the scenario's Default()):
///   run:       duration, log_period, relative_tolerance, integrator, snapshot_times, grid {lower,
///              upper, counts}
///   arm:       urdf, gravity, initial_positions, joint_damping, armature
///   …          the scenario's blocks (phantom, actuator, sensor, field, implicit_function,
///              x_task, posture, hierarchy, controller, hand, markers, marker_motion, …)
///   plant:     (LWR phantom) the simulated arm's model mismatch and drive effects: dynamics,
///              mass_percent, com_offset_m, inertia_percent, torque_noise_sigma,
///              coulomb_friction, friction_velocity, viscous_friction, period_jitter, seed

#include <array>
#include <cmath>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "dac/diagrams/experiments/config_io.h"
#include "dac/diagrams/lwr_phantom.h"
#include "dac/diagrams/planar_known_motion.h"
#include "dac/diagrams/planar_unknown_motion.h"
#include "dac/systems/analysis/simulator_config.h"
#include "dac/systems/framework/option_fields.h"

namespace dac::experiments {

/// The integrator of a run; its names (in configs and messages) are kRunIntegratorNames.
enum class RunIntegrator { kAdams, kRk3, kRk4, kRk5 };
inline constexpr std::array<std::pair<RunIntegrator, std::string_view>, 4> kRunIntegratorNames{
    {{RunIntegrator::kAdams, "adams"},
     {RunIntegrator::kRk3, "rk3"},
     {RunIntegrator::kRk4, "rk4"},
     {RunIntegrator::kRk5, "rk5"}}};

/// The Simulator's settings for `integrator` at `relative_tolerance`: NonStiffConfig (CVODE
/// Adams, fixed point) or ARKODE explicit Runge–Kutta of the named order.
systems::SimulatorConfig SimulatorConfigFor(RunIntegrator integrator, double relative_tolerance);

/// How a run is simulated and logged (not part of the diagram).
struct RunConfig {
  double duration = 10.0;    ///< s, > 0
  double log_period = 0.01;  ///< s, > 0: one CSV row per period
  /// CVODE (Adams, fixed point) relative tolerance. 1e-3: the summaries agree with 1e-4 to four
  /// significant digits (the 1 kHz controller restarts the integrator every millisecond anyway)
  /// and the runs are about 25 % faster.
  double relative_tolerance = 1e-3;
  /// The integrator: "adams" (CVODE Adams–Moulton with fixed-point iteration, NonStiffConfig) or
  /// "rk3"/"rk4"/"rk5" (ARKODE explicit Runge–Kutta of that order). Adams is the cheapest for the
  /// paper's runs; with joint friction and torque noise (plant.*) the joints' velocities carry
  /// millisecond transients that an order-1 restart of Adams at every 1 kHz tick resolves only
  /// with several small steps, while rk3 takes one step per tick: 2–3× fewer derivative
  /// evaluations there.
  RunIntegrator integrator = RunIntegrator::kAdams;
  Eigen::VectorXd snapshot_times = Eigen::Vector2d(2.5, 7.5);  ///< s: instants of Figs. 2 / 4
  /// The box on which the field is evaluated for the snapshots' surface (counts[i] = 1: that
  /// coordinate is fixed at lower[i], e.g. z for the planar runs).
  Eigen::Vector3d grid_lower = Eigen::Vector3d(0.0, -0.5, 0.0);
  Eigen::Vector3d grid_upper = Eigen::Vector3d(1.0, 0.1, 0.0);
  Eigen::Vector3d grid_counts = Eigen::Vector3d(161, 97, 1);
};

struct PlanarUnknownExampleConfig {
  RunConfig run;
  diagrams::PlanarUnknownMotionConfig scenario = diagrams::PlanarUnknownMotionConfig::Default();
  static PlanarUnknownExampleConfig Default();
};

struct PlanarKnownExampleConfig {
  RunConfig run;
  diagrams::PlanarKnownMotionConfig scenario = diagrams::PlanarKnownMotionConfig::Default();
  static PlanarKnownExampleConfig Default();
};

struct LwrPhantomExampleConfig {
  RunConfig run;
  diagrams::LwrPhantomConfig scenario = diagrams::LwrPhantomConfig::Default();
  static LwrPhantomExampleConfig Default();
};

// ------------------------------------------------------------------ field lists
// Each section is the VisitFields declared beside its struct (the block's own options, checked
// by its constructor with the same ranges: systems/framework/option_fields.h); what is here is
// the file's layout and the rules between sections.

template <class V>
void VisitRun(V& v, RunConfig& r) {
  v.Section("run", [&](V& s) {
    s.Number("duration", r.duration, Limits::Positive());
    s.Number("log_period", r.log_period, Limits::Positive());
    s.Number("relative_tolerance", r.relative_tolerance, Limits::OpenClosed(0.0, 0.1));
    s.Choice("integrator", r.integrator, kRunIntegratorNames);
    s.Vector("snapshot_times", r.snapshot_times, kAnyLength, Limits::NonNegative());
    s.Section("grid", [&](V& g) {
      g.Vector3("lower", r.grid_lower);
      g.Vector3("upper", r.grid_upper);
      g.Vector3("counts", r.grid_counts, Limits::Closed(1, 400));
      for (int i = 0; i < 3; ++i) {
        g.Check(r.grid_counts[i] == std::floor(r.grid_counts[i]), "counts",
                "must be whole numbers");
        g.Check(r.grid_upper[i] >= r.grid_lower[i], "upper", "must be >= lower in every entry");
      }
    });
  });
}

/// A section `key` holding the fields of `options` (its VisitFields).
template <class V, class Options>
void VisitSection(V& v, const std::string& key, Options& options) {
  v.Section(key, [&](V& s) { VisitFields(s, options); });
}

/// The sections every planar scenario has after its surface: field, implicit_function, x_task,
/// posture, hierarchy, controller_period.
template <class V, class Planar>
void VisitPlanarController(V& v, Planar& s) {
  VisitSection(v, "field", s.field);
  VisitSection(v, "implicit_function", s.implicit_function);
  VisitSection(v, "x_task", s.x_task);
  VisitSection(v, "posture", s.posture);
  VisitSection(v, "hierarchy", s.hierarchy);
  v.Number("controller_period", s.controller_period, Limits::Positive());
}

/// Compensation needs each point in each frame (or the tracked body, `tracked`).
template <class V>
void CheckCompensatedPoints(V& v, const diagrams::CompensationConfig& c,
                            const constraints::SampledCloudSensorOptions& sensor, bool tracked) {
  v.Check(!c.Enabled(sensor.latency) || tracked || sensor.point_dropout == 0.0, "compensation",
          "'compensation.model' needs every point in every frame: 'sensor.point_dropout' must be "
          "0 (got " +
              std::to_string(sensor.point_dropout) + "), or set 'compensation.model: off'");
}

template <class V>
void VisitFields(V& v, PlanarUnknownExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitSection(v, "arm", s.arm);
  VisitSection(v, "phantom", s.phantom);
  VisitSection(v, "actuator", s.actuator);
  VisitSection(v, "sensor", s.sensor);
  VisitSection(v, "compensation", s.compensation);
  CheckCompensatedPoints(v, s.compensation, s.sensor, false);
  VisitPlanarController(v, s);
}

template <class V>
void VisitFields(V& v, PlanarKnownExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitSection(v, "arm", s.arm);
  v.String("template_file", s.template_file);
  VisitSection(v, "marker_motion", s.marker_motion);
  VisitSection(v, "markers", s.markers);
  VisitPlanarController(v, s);
}

template <class V>
void VisitFields(V& v, LwrPhantomExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitSection(v, "arm", s.arm);
  VisitSection(v, "phantom", s.phantom);
  VisitSection(v, "actuator", s.actuator);
  v.Number("truth_spacing", s.truth_spacing, Limits::Positive());
  v.Boolean("predicted", s.predicted);
  VisitSection(v, "markers", s.markers);
  VisitSection(v, "sensor", s.sensor);
  VisitSection(v, "compensation", s.compensation);
  CheckCompensatedPoints(v, s.compensation, s.sensor, s.predicted);
  VisitSection(v, "field", s.field);
  const double threshold = constraints::ImplicitField(s.field).threshold();
  v.Section("controller", [&](V& k) {
    VisitFields(k, s.controller);
    k.Check(s.controller.disengage_level < threshold, "f_disengage",
            "must be below the field's threshold T = psi(r_min) = " + std::to_string(threshold) +
                " (f never exceeds T, so the tool could never disengage), got " +
                std::to_string(s.controller.disengage_level));
  });
  VisitSection(v, "hand", s.hand);
  v.Number("controller_period", s.controller_period, Limits::Positive());
  VisitSection(v, "plant", s.plant);
}

}  // namespace dac::experiments
