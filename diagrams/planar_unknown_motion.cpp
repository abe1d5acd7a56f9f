#include "dac/diagrams/planar_unknown_motion.h"

namespace dac::diagrams {

PlanarUnknownMotionConfig PlanarUnknownMotionConfig::Default() {
  PlanarUnknownMotionConfig c;
  c.arm.urdf = "package://dac/models/planar3.urdf";
  c.arm.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  // End effector 3.5 cm above the surface row at x = 0.7 (inside the field's reach R).
  c.arm.initial_positions = Eigen::Vector3d(0.42158702, -0.96586819, -0.88363418);
  // The surface: a row of points along x (0.2 … 1.0 m) at y = −0.3, moving along +y; its middle
  // moves most (PhantomDynamics' deformation shape).
  c.phantom.shape = constraints::PhantomShape::kRectangle;
  c.phantom.centre = Eigen::Vector3d(0.6, -0.3, 0.0);
  c.phantom.normal = Eigen::Vector3d::UnitY();
  c.phantom.half_width = 0.4;
  c.phantom.half_length = 0.001;  // one row (in z = 0)
  c.phantom.spacing = 0.01;
  c.phantom.rim_fraction = 0.3;
  c.phantom.marker_offsets = {Eigen::Vector2d(0.0, 0.0)};
  c.actuator = {.amplitude = 0.02, .frequency_hz = 0.5, .phase = 0.0, .bias = 0.0};
  c.sensor.rate = 40.0;
  c.field.radius = 0.05;
  c.field.r_min = 0.025;
  // The moving surfaces are re-indexed only after they moved 0.1 R (queries: ~1.3x candidates).
  c.field.skin = 0.1;
  // Kd = 2√Kp: critical (e = f/‖J_f J‖). Stiff, so each 40 Hz update's error decays within the
  // frame (ω = 100 rad/s: (1 + ωt) e^{−ωt} = 0.29 after 25 ms).
  c.implicit_function = {.kp = 10000.0, .kd = 200.0, .use_feed_forward = false};
  c.x_task = XTaskConfig{};
  c.posture = PostureConfig{};
  c.hierarchy = {.compensate_gravity = true, .compensate_coriolis = true};
  return c;
}

PlanarScenarioConfig ToPlanarScenario(const PlanarUnknownMotionConfig& c) {
  PlanarScenarioConfig s;
  static_cast<PlanarControllerConfig&>(s) = c;
  s.surface = static_cast<const UnknownSurfaceMotion&>(c);
  return s;
}

ExperimentDiagram BuildPlanarUnknownMotion(const PlanarUnknownMotionConfig& c,
                                           const RobotChoice& robot_choice) {
  return BuildPlanarScenario(ToPlanarScenario(c), robot_choice);
}

}  // namespace dac::diagrams
