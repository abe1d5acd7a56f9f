// RunRecorder: one row per log period from its inputs, with the clearance to the true surface
// and its sign from the surface normal (negative through the surface, in the world frame even
// when the true field's cloud is held in a moving frame), NaN without a normal.
#include "dac/diagrams/experiments/run_recorder.h"

#include <gtest/gtest.h>

#include <cmath>

#include "dac/systems/analysis/simulator.h"

namespace dac::experiments {
namespace {

// A 5 cm square of points in the plane z = 0, 5 mm apart.
constraints::ImplicitField Plane() {
  Eigen::Matrix3Xd p(3, 121);
  int k = 0;
  for (int i = 0; i < 11; ++i) {
    for (int j = 0; j < 11; ++j) p.col(k++) = Eigen::Vector3d(0.005 * i, 0.005 * j, 0.0);
  }
  return constraints::ImplicitField(constraints::PointCloud(p), {.radius = 0.01, .r_min = 0.005});
}

// The signed clearance of the first row for a tool at `tool`.
double SignedClearance(const Eigen::Vector3d& tool, const constraints::ImplicitField& truth,
                       const Eigen::Vector3d& normal, double* clearance = nullptr) {
  RunRecorder recorder(1, 0.1, false, normal);
  systems::Simulator simulator(recorder);
  systems::Context& c = simulator.get_mutable_context();
  recorder.get_tool_position_input_port().FixValue(&c, tool);
  recorder.get_target_position_input_port().FixValue(&c, Eigen::Vector3d::Zero());
  recorder.get_user_force_input_port().FixValue(&c, Eigen::Vector3d::Zero());
  recorder.get_engaged_input_port().FixValue(&c, Eigen::VectorXd::Zero(1));
  recorder.get_level_set_input_port().FixValue(&c, Eigen::VectorXd::Zero(1));
  recorder.get_torque_input_port().FixValue(&c, Eigen::VectorXd::Zero(1));
  recorder.get_true_field_input_port().FixValue(&c, truth);
  recorder.get_robot_state_input_port().FixValue(
      &c, multibody::RobotState{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)});
  recorder.get_last_switch_input_port().FixValue(&c, Eigen::Vector3d::Zero());
  simulator.Initialize();
  simulator.AdvanceTo(0.25);
  const RunLog& log = recorder.GetLog(simulator.get_context());
  EXPECT_EQ(log.num_rows(), 3);  // t = 0, 0.1, 0.2
  if (clearance != nullptr) *clearance = log.Column("clearance")[0];
  return log.Column("signed_clearance")[0];
}

TEST(RunRecorder, SignedClearanceIsNegativeThroughTheSurface) {
  const auto plane = Plane();
  double d = 0.0;
  EXPECT_DOUBLE_EQ(SignedClearance({0.02, 0.02, 0.003}, plane, Eigen::Vector3d::UnitZ(), &d),
                   0.003);
  EXPECT_DOUBLE_EQ(d, 0.003);
  EXPECT_DOUBLE_EQ(SignedClearance({0.02, 0.02, -0.002}, plane, Eigen::Vector3d::UnitZ(), &d),
                   -0.002);
  EXPECT_DOUBLE_EQ(d, 0.002);  // the unsigned clearance is unchanged
  // The normal's length does not matter; its direction does.
  EXPECT_DOUBLE_EQ(SignedClearance({0.02, 0.02, -0.002}, plane, {0, 0, -5}), 0.002);
}

TEST(RunRecorder, SignedClearanceUsesTheWorldPositionOfAMovingCloud) {
  auto plane = Plane();
  constraints::FrameMotion lifted;
  lifted.translation = Eigen::Vector3d(0.0, 0.0, 0.01);  // the plane is at z = 0.01
  plane.SetFrameMotion(lifted);
  EXPECT_NEAR(SignedClearance({0.02, 0.02, 0.006}, plane, Eigen::Vector3d::UnitZ()), -0.004, 1e-15);
  EXPECT_NEAR(SignedClearance({0.02, 0.02, 0.013}, plane, Eigen::Vector3d::UnitZ()), 0.003, 1e-15);
}

TEST(RunRecorder, NoNormalGivesNaN) {
  EXPECT_TRUE(std::isnan(SignedClearance({0.02, 0.02, -0.002}, Plane(), Eigen::Vector3d::Zero())));
}

}  // namespace
}  // namespace dac::experiments
