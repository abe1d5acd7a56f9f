// RobotModel allocates nothing per call after the first call with a workspace. This binary
// counts heap allocations: allocation_counter.h replaces the global operator new and the C
// allocator (Eigen's temporaries use malloc, not new) with counters (not a mock).
#include <gtest/gtest.h>

#include "allocation_counter.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::multibody {
namespace {

RobotModel Lwr() {
  return RobotModel::FromUrdfFile(std::string(DAC_SOURCE_DIR) +
                                  "/systems/multibody/models/lwr4plus.urdf");
}

// Guards the test below against a counter that sees nothing: making a workspace inside the
// library (its buffers) must be counted.
TEST(RobotModelAllocations, CounterSeesAllocationsInsideTheLibrary) {
  const RobotModel model = Lwr();
  const long before = test::g_allocations;
  RobotWorkspace ws = model.MakeWorkspace();
  EXPECT_GT(test::g_allocations - before, 10);
}

TEST(RobotModelAllocations, NoAllocationPerDynamicsCallAfterWarmUp) {
  const RobotModel model = Lwr();
  RobotWorkspace ws = model.MakeWorkspace();
  const int n = model.num_joints();
  RobotDynamics dyn(n);
  Eigen::MatrixXd a(n, n), j3(3, n), j6(6, n);
  Eigen::VectorXd b(n), g(n), qdd(n), tau = Eigen::VectorXd::Constant(n, 1.0);
  Eigen::VectorXd q = Eigen::VectorXd::LinSpaced(n, -1.0, 1.0),
                  v = Eigen::VectorXd::Constant(n, 0.3);
  Vector6d w;
  w << 0.1, 0.2, 0.3, 1.0, 2.0, 3.0;
  const Station s = model.tool();

  auto all_calls = [&] {
    model.ComputeDynamics(ws, q, v, dyn);
    model.ForwardDynamics(ws, q, v, tau, w, qdd);
    model.MassMatrix(ws, q, a);
    model.Coriolis(ws, q, v, b);
    model.Gravity(ws, q, g);
    model.StationJacobian(ws, q, s, j3);
    model.SpatialJacobian(ws, q, s, j6);
    volatile double sink =
        model.StationBiasAcceleration(ws, q, v, s).x() + model.StationPosition(ws, q, s).x() +
        model.StationVelocity(ws, q, v, s).x() + model.LinkPose(ws, q, s.link).translation().x() +
        model.KineticEnergy(ws, q, v) + model.PotentialEnergy(ws, q);
    (void)sink;
  };
  all_calls();  // warm-up
  for (int step = 0; step < 100; ++step) {
    q.array() += 0.01;  // a new configuration every step: everything is realized again
    v.array() -= 0.02;
    const long before = test::g_allocations;
    all_calls();
    const long after = test::g_allocations;
    ASSERT_EQ(after - before, 0) << "allocations at step " << step;
  }
}

}  // namespace
}  // namespace dac::multibody
