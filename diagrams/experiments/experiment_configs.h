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

template <class V>
void VisitArm(V& v, diagrams::ArmConfig& a) {
  v.Section("arm", [&](V& s) {
    s.String("urdf", a.urdf);
    s.Vector3("gravity", a.gravity);
    s.Vector("initial_positions", a.initial_positions);
    s.Vector("joint_damping", a.joint_damping, kAnyLengthOrEmpty, Limits::NonNegative());
    s.Vector("armature", a.armature, kAnyLengthOrEmpty, Limits::NonNegative());
  });
}

template <class V>
void VisitSinusoid(V& v, const std::string& key, diagrams::Sinusoid1& m) {
  v.Section(key, [&](V& s) {
    s.Number("amplitude", m.amplitude);
    s.Number("frequency_hz", m.frequency_hz, Limits::NonNegative());
    s.Number("phase", m.phase);
    s.Number("bias", m.bias);
  });
}

template <class V>
void VisitSinusoid3(V& v, const std::string& key, diagrams::Sinusoid3& m) {
  v.Section(key, [&](V& s) {
    s.Vector3("amplitude", m.amplitude);
    s.Vector3("frequency_hz", m.frequency_hz, Limits::NonNegative());
    s.Vector3("phase", m.phase);
    s.Vector3("bias", m.bias);
  });
}

template <class V>
void VisitField(V& v, constraints::ImplicitFieldOptions& f) {
  v.Section("field", [&](V& s) {
    s.Number("radius", f.radius, Limits::Positive());
    s.Number("r_min", f.r_min, Limits::Positive());
    s.Check(f.r_min < f.radius, "r_min",
            "must be smaller than field.radius (" + std::to_string(f.radius) + "), got " +
                std::to_string(f.r_min));
    s.Number("skin", f.skin, Limits::NonNegative());
  });
}

template <class V>
void VisitPhantom(V& v, constraints::PhantomOptions& p) {
  v.Section("phantom", [&](V& s) {
    s.Number("natural_frequency", p.natural_frequency, Limits::Positive());
    s.Number("damping_ratio", p.damping_ratio, Limits::NonNegative());
    std::string shape = p.shape == constraints::PhantomShape::kDome ? "dome" : "rectangle";
    s.Choice("shape", shape, {"rectangle", "dome"});
    p.shape =
        shape == "dome" ? constraints::PhantomShape::kDome : constraints::PhantomShape::kRectangle;
    s.Number("half_width", p.half_width, Limits::Positive());
    s.Number("half_length", p.half_length, Limits::Positive());
    s.Number("dome_radius", p.dome_radius, Limits::Positive());
    s.Number("spacing", p.spacing, Limits::Positive());
    s.Number("rim_fraction", p.rim_fraction, Limits::Closed(0.0, 1.0));
    s.Vector3("centre", p.centre);
    s.Vector3("normal", p.normal);
    s.Check(p.normal.norm() > 0.0, "normal", "must not be the zero vector");
    Eigen::MatrixXd offsets(2, static_cast<Eigen::Index>(p.marker_offsets.size()));
    for (std::size_t k = 0; k < p.marker_offsets.size(); ++k) {
      offsets.col(static_cast<Eigen::Index>(k)) = p.marker_offsets[k];
    }
    s.Matrix("marker_offsets", offsets, 2);
    p.marker_offsets.clear();
    for (Eigen::Index k = 0; k < offsets.cols(); ++k) p.marker_offsets.emplace_back(offsets.col(k));
    s.Number("initial_displacement", p.initial_displacement);
    s.Number("initial_velocity", p.initial_velocity);
  });
}

template <class V>
void VisitSensor(V& v, constraints::SampledCloudSensorOptions& o) {
  v.Section("sensor", [&](V& s) {
    s.Number("rate", o.rate, Limits::Positive());
    s.Number("offset", o.offset, Limits::NonNegative());
    s.Number("latency", o.latency, Limits::NonNegative());
    s.Number("noise_sigma", o.noise_sigma, Limits::NonNegative());
    s.Number("point_dropout", o.point_dropout, Limits::Closed(0.0, 1.0));
    s.Number("frame_dropout", o.frame_dropout, Limits::Closed(0.0, 1.0));
    s.Integer("seed", o.seed);
  });
}

/// Latency compensation of a sensed surface (diagrams/surface_compensation.h).
template <class V>
void VisitCompensation(V& v, diagrams::CompensationConfig& c) {
  v.Section("compensation", [&](V& s) {
    std::string model = diagrams::CompensationModelName(c);
    s.Choice("model", model, {"auto", "off", "constant_acceleration", "quasi_periodic"});
    diagrams::SetCompensationModel(model, &c);
    s.Boolean("feed_forward", c.feed_forward);
    auto& f = c.predictor.filter;
    s.Number("measurement_sigma", f.measurement_sigma, Limits::Positive());
    s.Number("jerk_psd", f.jerk_psd, Limits::NonNegative());
    s.Integer("harmonics", f.harmonics);
    s.Check(f.harmonics >= 1 && f.harmonics <= 4, "harmonics",
            "must be 1 to 4, got " + std::to_string(f.harmonics));
    s.Number("initial_frequency_hz", f.initial_frequency_hz, Limits::Positive());
    s.Number("max_horizon", f.max_horizon, Limits::Positive());
    s.Number("restart_after", f.restart_after, Limits::Positive());
    s.Number("max_future", c.predictor.max_future, Limits::NonNegative());
    s.Number("blend_time", c.predictor.blend_time, Limits::NonNegative());
    s.Number("margin_gain", c.margin_gain, Limits::NonNegative());
    s.Number("max_margin", c.max_margin, Limits::Positive());
  });
}

template <class V>
void VisitImplicitFunction(V& v, control::ImplicitFunctionTaskLaw::Parameters& p) {
  v.Section("implicit_function", [&](V& s) {
    s.Number("kp", p.kp, Limits::NonNegative());
    s.Number("kd", p.kd, Limits::NonNegative());
    s.Number("min_jacobian_norm", p.min_jacobian_norm, Limits::Positive());
  });
}

template <class V>
void VisitXTask(V& v, diagrams::XTaskConfig& x) {
  v.Section("x_task", [&](V& s) {
    s.Number("centre", x.centre);
    s.Number("amplitude", x.amplitude);
    s.Number("frequency_hz", x.frequency_hz, Limits::NonNegative());
    s.Number("phase", x.phase);
    s.Number("kp", x.kp, Limits::NonNegative());
    s.Number("kd", x.kd, Limits::NonNegative());
  });
}

template <class V>
void VisitPosture(V& v, diagrams::PostureConfig& p) {
  v.Section("posture", [&](V& s) {
    s.Number("kp", p.kp, Limits::NonNegative());
    s.Number("kd", p.kd, Limits::NonNegative());
    s.Vector("target", p.target, kAnyLengthOrEmpty);
  });
}

template <class V>
void VisitHierarchy(V& v, control::TaskHierarchyOptions& h) {
  v.Section("hierarchy", [&](V& s) {
    s.Boolean("compensate_gravity", h.compensate_gravity);
    s.Boolean("compensate_coriolis", h.compensate_coriolis);
    s.Number("singular_value_tolerance", h.singular_value_tolerance, Limits::NonNegative());
  });
}

template <class V>
void VisitControllerPeriod(V& v, double& period) {
  v.Number("controller_period", period, Limits::Positive());
}

/// The simulated arm's departures from the controller's model (diagrams/plant_effects.h); the
/// per-joint keys take one number (every joint) or a list (one per joint). Read after
/// controller_period, which bounds period_jitter.
template <class V>
void VisitPlant(V& v, diagrams::PlantConfig& p, double controller_period) {
  v.Section("plant", [&](V& s) {
    s.Choice("dynamics", p.dynamics, diagrams::kPlantDynamicsNames);
    s.Number("mass_percent", p.mass_percent, Limits{0.0, 100.0, false, true});
    s.Number("com_offset_m", p.com_offset_m, Limits::NonNegative());
    s.Number("inertia_percent", p.inertia_percent, Limits{0.0, 100.0, false, true});
    s.Vector("torque_noise_sigma", p.torque_noise_sigma, kScalarOrAnyLengthOrEmpty,
             Limits::NonNegative());
    s.Vector("coulomb_friction", p.coulomb_friction, kScalarOrAnyLengthOrEmpty,
             Limits::NonNegative());
    s.Number("friction_velocity", p.friction_velocity, Limits::Positive());
    s.Vector("viscous_friction", p.viscous_friction, kScalarOrAnyLengthOrEmpty,
             Limits::NonNegative());
    s.Number("period_jitter", p.period_jitter, Limits::NonNegative());
    s.Check(p.period_jitter < controller_period, "period_jitter",
            "must be below controller_period (" + std::to_string(controller_period) +
                " s: the commands must arrive in order), got " + std::to_string(p.period_jitter));
    s.Integer("seed", p.seed);
  });
}

template <class V>
void VisitFields(V& v, PlanarUnknownExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitArm(v, s.arm);
  VisitPhantom(v, s.phantom);
  VisitSinusoid(v, "actuator", s.actuator);
  VisitSensor(v, s.sensor);
  VisitCompensation(v, s.compensation);
  v.Check(!s.compensation.Enabled(s.sensor.latency) || s.sensor.point_dropout == 0.0,
          "compensation",
          "'compensation.model' needs every point in every frame: 'sensor.point_dropout' must be "
          "0 (got " +
              std::to_string(s.sensor.point_dropout) + "), or set 'compensation.model: off'");
  VisitField(v, s.field);
  VisitImplicitFunction(v, s.implicit_function);
  VisitXTask(v, s.x_task);
  VisitPosture(v, s.posture);
  VisitHierarchy(v, s.hierarchy);
  VisitControllerPeriod(v, s.controller_period);
}

template <class V>
void VisitFields(V& v, PlanarKnownExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitArm(v, s.arm);
  v.String("template_file", s.template_file);
  VisitSinusoid3(v, "marker_motion", s.marker_motion);
  v.Section("markers",
            [&](V& m) { m.Number("hold_period", s.markers.hold_period, Limits::NonNegative()); });
  VisitField(v, s.field);
  VisitImplicitFunction(v, s.implicit_function);
  VisitXTask(v, s.x_task);
  VisitPosture(v, s.posture);
  VisitHierarchy(v, s.hierarchy);
  VisitControllerPeriod(v, s.controller_period);
}

template <class V>
void VisitFields(V& v, LwrPhantomExampleConfig& c) {
  VisitRun(v, c.run);
  auto& s = c.scenario;
  VisitArm(v, s.arm);
  VisitPhantom(v, s.phantom);
  VisitSinusoid(v, "actuator", s.actuator);
  v.Number("truth_spacing", s.truth_spacing, Limits::Positive());
  v.Boolean("predicted", s.predicted);
  v.Section("markers",
            [&](V& m) { m.Number("hold_period", s.markers.hold_period, Limits::NonNegative()); });
  VisitSensor(v, s.sensor);
  VisitCompensation(v, s.compensation);
  v.Check(!s.compensation.Enabled(s.sensor.latency) || s.predicted || s.sensor.point_dropout == 0.0,
          "compensation",
          "'compensation.model' needs corresponding points: 'sensor.point_dropout' must be 0 "
          "(got " +
              std::to_string(s.sensor.point_dropout) + "), or set 'compensation.model: off'");
  VisitField(v, s.field);
  const double threshold = constraints::ImplicitField(s.field).threshold();
  auto& o = s.controller;
  v.Section("controller", [&](V& k) {
    k.Number("f_engage", o.engage_level);
    k.Number("f_disengage", o.disengage_level);
    k.Check(o.disengage_level > o.engage_level, "f_disengage",
            "must be greater than f_engage (" + std::to_string(o.engage_level) + "), got " +
                std::to_string(o.disengage_level));
    k.Check(o.disengage_level < threshold, "f_disengage",
            "must be below the field's threshold T = psi(r_min) = " + std::to_string(threshold) +
                " (f never exceeds T, so the tool could never disengage), got " +
                std::to_string(o.disengage_level));
    VisitImplicitFunction(k, o.implicit_function);
    k.Section("cartesian", [&](V& t) {
      t.Number("kp", o.cartesian.kp, Limits::NonNegative());
      t.Number("kd", o.cartesian.kd, Limits::NonNegative());
    });
    k.Section("tangent", [&](V& t) {
      t.Number("kp", o.tangent.kp, Limits::NonNegative());
      t.Number("kd", o.tangent.kd, Limits::NonNegative());
    });
    k.Section("posture", [&](V& t) {
      t.Number("kp", o.posture.kp, Limits::NonNegative());
      t.Number("kd", o.posture.kd, Limits::NonNegative());
      t.Vector("target", o.posture_target, kAnyLengthOrEmpty);
    });
    VisitHierarchy(k, o.hierarchy);
    k.Boolean("use_witnesses", o.use_witnesses);
    k.Number("mode_update_period", o.mode_update_period, Limits::NonNegative());
  });
  auto& h = s.hand;
  v.Section("hand", [&](V& k) {
    // waypoints: [[t, x, y, z], ...]
    Eigen::MatrixXd waypoints(4, static_cast<Eigen::Index>(h.times.size()));
    for (Eigen::Index i = 0; i < waypoints.cols(); ++i) {
      waypoints(0, i) = h.times[static_cast<std::size_t>(i)];
      waypoints.block(1, i, 3, 1) = h.positions.col(i);
    }
    k.Matrix("waypoints", waypoints, 4);
    k.Check(waypoints.cols() >= 2, "waypoints", "needs at least 2 waypoints [t, x, y, z]");
    for (Eigen::Index i = 1; i < waypoints.cols(); ++i) {
      k.Check(waypoints(0, i) > waypoints(0, i - 1), "waypoints",
              "times must increase strictly (waypoint " + std::to_string(i) + ")");
    }
    h.times.clear();
    for (Eigen::Index i = 0; i < waypoints.cols(); ++i) h.times.push_back(waypoints(0, i));
    h.positions = waypoints.bottomRows(3);
    k.Boolean("cubic", h.cubic);
    k.Number("stiffness", h.spring.stiffness, Limits::NonNegative());
    k.Number("damping", h.spring.damping, Limits::NonNegative());
    k.Number("max_force", h.spring.max_force, Limits::Positive());
  });
  VisitControllerPeriod(v, s.controller_period);
  VisitPlant(v, s.plant, s.controller_period);
}

}  // namespace dac::experiments
