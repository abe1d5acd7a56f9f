#include "dac/diagrams/planar_known_motion.h"

namespace dac::diagrams {

PlanarKnownMotionConfig PlanarKnownMotionConfig::Default() {
  PlanarKnownMotionConfig c;
  c.arm.urdf = "package://dac/models/planar3.urdf";
  c.arm.gravity = Eigen::Vector3d(0.0, -9.81, 0.0);
  // End effector 3.5 cm above the crest of the wave at x = 0.7.
  c.arm.initial_positions = Eigen::Vector3d(0.47124535, -0.97646709, -0.91571407);
  c.template_file = "package://dac/data/wave_template.xyz";
  c.marker_motion.amplitude = Eigen::Vector3d(0.02, 0.02, 0.0);
  c.marker_motion.frequency_hz = Eigen::Vector3d(0.3, 0.5, 0.5);
  c.marker_motion.phase = Eigen::Vector3d::Zero();
  c.marker_motion.bias = Eigen::Vector3d(0.6, -0.3, 0.0);
  c.markers.hold_period = 0.01;
  c.field.radius = 0.05;
  c.field.r_min = 0.025;
  c.implicit_function = {.kp = 400.0, .kd = 40.0, .use_feed_forward = true};
  c.hierarchy = {.compensate_gravity = true, .compensate_coriolis = true};
  return c;
}

PlanarScenarioConfig ToPlanarScenario(const PlanarKnownMotionConfig& c) {
  PlanarScenarioConfig s;
  static_cast<PlanarControllerConfig&>(s) = c;
  s.surface = static_cast<const KnownSurfaceMotion&>(c);
  return s;
}

ExperimentDiagram BuildPlanarKnownMotion(const PlanarKnownMotionConfig& c,
                                         const RobotChoice& robot_choice) {
  return BuildPlanarScenario(ToPlanarScenario(c), robot_choice);
}

}  // namespace dac::diagrams
