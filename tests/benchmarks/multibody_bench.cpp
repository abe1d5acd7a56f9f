// dac_bench_multibody — the cost of one controller tick's robot quantities on the LWR 4+:
// A(q), b(q, q̇), g(q), the tool point's translational Jacobian and J̇q̇ (and its position and
// velocity).
//
//   BM_RobotDynamics/lwr  dac::multibody::RobotModel::ComputeDynamics (one call, no allocation)
//   BM_RawSimbody/lwr     the same quantities straight from Simbody's operators, on a Simbody
//                         tree built here from the same URDF (baseline for RobotModel)
//   BM_SimbodyModel/lwr   dac::simbody::SimbodyModel::ComputeDynamics: the same operators on the
//                         tree dac::simbody builds from the RobotModel (the SimbodyPlant's
//                         "dynamics" output)
//   BM_KdlDynamics/lwr    orocos-kdl ChainDynParam (JntToMass, JntToCoriolis, JntToGravity) and
//                         ChainJntToJacSolver: an outside reference (no J̇q̇ in this set)
//
// Every benchmark cycles through the same 64 random (q, q̇), so that nothing can be cached
// between iterations, and checks at set-up that its numbers agree with RobotModel's.
//
// This translation unit includes Simbody: compiled as C++17 without NDEBUG (systems/README.md).
#include <Simbody.h>
#include <benchmark/benchmark.h>

#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chaindynparam.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <random>

#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/simbody/simbody_model.h"

namespace {

namespace mb = dac::multibody;

const std::string kLwr = std::string(DAC_SOURCE_DIR) + "/systems/multibody/models/lwr4plus.urdf";
constexpr int kSamples = 64;

struct Samples {
  std::vector<Eigen::VectorXd> q, v;
};

const Samples& RandomStates() {
  static const Samples s = [] {
    Samples out;
    std::mt19937 rng(42);
    std::uniform_real_distribution<double> pos(-2.0, 2.0), vel(-1.5, 1.5);
    for (int i = 0; i < kSamples; ++i) {
      Eigen::VectorXd q(7), v(7);
      for (int k = 0; k < 7; ++k) {
        q[k] = pos(rng);
        v[k] = vel(rng);
      }
      out.q.push_back(q);
      out.v.push_back(v);
    }
    return out;
  }();
  return s;
}

const mb::RobotModel& Model() {
  static const mb::RobotModel m = mb::RobotModel::FromUrdfFile(kLwr);
  return m;
}

mb::RobotDynamics Reference(int sample) {
  mb::RobotWorkspace ws = Model().MakeWorkspace();
  mb::RobotDynamics d(7);
  Model().ComputeDynamics(ws, RandomStates().q[sample], RandomStates().v[sample], d);
  return d;
}

// The serial chain of a URDF, root to the last link, as urdfdom reads it.
std::vector<urdf::JointConstSharedPtr> Chain(const urdf::ModelInterface& model) {
  std::vector<urdf::JointConstSharedPtr> chain;
  urdf::LinkConstSharedPtr link = model.getRoot();
  while (!link->child_joints.empty()) {
    chain.push_back(link->child_joints.front());
    link = model.getLink(link->child_joints.front()->child_link_name);
  }
  return chain;
}

urdf::ModelInterfaceSharedPtr ReadUrdf() {
  urdf::ModelInterfaceSharedPtr m = urdf::parseURDFFile(kLwr);
  if (!m) throw std::runtime_error("cannot read " + kLwr);
  return m;
}

// ---------------------------------------------------------------------------------------------
void BM_RobotDynamics(benchmark::State& state) {
  const mb::RobotModel& model = Model();
  mb::RobotWorkspace ws = model.MakeWorkspace();
  mb::RobotDynamics d(7);
  const Samples& s = RandomStates();
  int i = 0;
  for (auto _ : state) {
    model.ComputeDynamics(ws, s.q[i], s.v[i], d);
    benchmark::DoNotOptimize(d.mass_matrix.data());
    benchmark::DoNotOptimize(d.tool_bias_acceleration.data());
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_RobotDynamics)->Name("BM_RobotDynamics/lwr");

// ---------------------------------------------------------------------------------------------
// Simbody straight: Pin mobilizers about the URDF axes, Weld for the tool frame.
struct RawSimbody {
  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::State state;
  SimTK::MobilizedBodyIndex tool;
  SimTK::Vec3 gravity{0, 0, -9.81};

  RawSimbody() {
    const urdf::ModelInterfaceSharedPtr model = ReadUrdf();
    SimTK::MobilizedBody parent = matter.Ground();
    for (const urdf::JointConstSharedPtr& j : Chain(*model)) {
      const urdf::LinkConstSharedPtr link = model->getLink(j->child_link_name);
      SimTK::MassProperties mp(0, SimTK::Vec3(0), SimTK::Inertia(0));
      if (link->inertial) {
        const urdf::Inertial& in = *link->inertial;  // the LWR file has rpy = 0 everywhere
        const SimTK::Vec3 c(in.origin.position.x, in.origin.position.y, in.origin.position.z);
        const SimTK::Inertia ic(SimTK::Vec3(in.ixx, in.iyy, in.izz),
                                SimTK::Vec3(in.ixy, in.ixz, in.iyz));
        mp = SimTK::MassProperties(in.mass, c, ic.shiftFromMassCenter(c, in.mass));
      }
      const urdf::Vector3& p = j->parent_to_joint_origin_transform.position;
      const SimTK::Vec3 offset(p.x, p.y, p.z);
      if (j->type == urdf::Joint::FIXED) {
        parent = SimTK::MobilizedBody::Weld(parent, SimTK::Transform(offset),
                                            SimTK::Body::Rigid(mp), SimTK::Transform());
        tool = parent.getMobilizedBodyIndex();
        continue;
      }
      // Pin turns about z of its frames: align z with the URDF axis.
      const SimTK::Rotation r(SimTK::UnitVec3(j->axis.x, j->axis.y, j->axis.z), SimTK::ZAxis);
      parent = SimTK::MobilizedBody::Pin(parent, SimTK::Transform(r, offset),
                                         SimTK::Body::Rigid(mp), SimTK::Transform(r));
      tool = parent.getMobilizedBodyIndex();
    }
    system.realizeTopology();
    state = system.getDefaultState();
  }
};

void BM_RawSimbody(benchmark::State& state) {
  RawSimbody sb;
  const int nb = sb.matter.getNumBodies();
  SimTK::Matrix m(7, 7), js(3, 7);
  SimTK::Vector b(7), g(7);
  SimTK::Vector_<SimTK::SpatialVec> fg(nb, SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0)));
  const SimTK::Vector no_forces, no_udot;
  const SimTK::Vector_<SimTK::SpatialVec> no_body_forces;
  SimTK::Array_<SimTK::MobilizedBodyIndex> bodies(1, sb.tool);
  SimTK::Array_<SimTK::Vec3> stations(1, SimTK::Vec3(0));
  SimTK::Vector_<SimTK::Vec3> bias(1);
  SimTK::Vec3 x, xd;
  const Samples& s = RandomStates();
  auto tick = [&](int i) {
    SimTK::Vector& sq = sb.state.updQ();
    for (int k = 0; k < 7; ++k) sq[k] = s.q[i][k];
    SimTK::Vector& su = sb.state.updU();
    for (int k = 0; k < 7; ++k) su[k] = s.v[i][k];
    sb.system.realize(sb.state, SimTK::Stage::Velocity);
    sb.matter.calcM(sb.state, m);
    sb.matter.calcResidualForceIgnoringConstraints(sb.state, no_forces, no_body_forces, no_udot, b);
    for (int k = 1; k < nb; ++k) {
      const SimTK::MobilizedBody& mob = sb.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(k));
      const SimTK::Vec3 f = mob.getBodyMass(sb.state) * sb.gravity;
      fg[k] = SimTK::SpatialVec(
          (mob.getBodyRotation(sb.state) * mob.getBodyMassCenterStation(sb.state)) % f, f);
    }
    sb.matter.multiplyBySystemJacobianTranspose(sb.state, fg, g);  // −g
    sb.matter.calcStationJacobian(sb.state, bodies, stations, js);
    sb.matter.calcBiasForStationJacobian(sb.state, bodies, stations, bias);
    const SimTK::MobilizedBody& t = sb.matter.getMobilizedBody(sb.tool);
    x = t.getBodyOriginLocation(sb.state);
    xd = t.getBodyOriginVelocity(sb.state);
  };
  // Agreement with RobotModel at sample 0.
  tick(0);
  const mb::RobotDynamics ref = Reference(0);
  double err = 0;
  for (int r = 0; r < 7; ++r) {
    err = std::max(err, std::abs(b[r] - ref.coriolis[r]) + std::abs(-g[r] - ref.gravity[r]));
    for (int c = 0; c < 7; ++c) err = std::max(err, std::abs(m(r, c) - ref.mass_matrix(r, c)));
    for (int k = 0; k < 3; ++k) err = std::max(err, std::abs(js(k, r) - ref.tool_jacobian(k, r)));
  }
  for (int k = 0; k < 3; ++k)
    err = std::max(err, std::abs(bias[0][k] - ref.tool_bias_acceleration[k]));
  if (err > 1e-9)
    state.SkipWithError(("Simbody and RobotModel disagree by " + std::to_string(err)).c_str());
  int i = 0;
  for (auto _ : state) {
    tick(i);
    benchmark::DoNotOptimize(&m(0, 0));
    benchmark::DoNotOptimize(&bias[0]);
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_RawSimbody)->Name("BM_RawSimbody/lwr");

void BM_SimbodyModel(benchmark::State& state) {
  const dac::simbody::SimbodyModel model(Model());
  dac::simbody::SimbodyWorkspace ws = model.MakeWorkspace();
  mb::RobotDynamics d(7);
  const Samples& s = RandomStates();
  model.ComputeDynamics(ws, s.q[0], s.v[0], d);
  const mb::RobotDynamics ref = Reference(0);
  const double err = std::max({(d.mass_matrix - ref.mass_matrix).cwiseAbs().maxCoeff(),
                               (d.coriolis - ref.coriolis).cwiseAbs().maxCoeff(),
                               (d.gravity - ref.gravity).cwiseAbs().maxCoeff(),
                               (d.tool_jacobian - ref.tool_jacobian).cwiseAbs().maxCoeff(),
                               (d.tool_bias_acceleration - ref.tool_bias_acceleration).norm()});
  if (err > 1e-9)
    state.SkipWithError(("SimbodyModel and RobotModel disagree by " + std::to_string(err)).c_str());
  int i = 0;
  for (auto _ : state) {
    model.ComputeDynamics(ws, s.q[i], s.v[i], d);
    benchmark::DoNotOptimize(d.mass_matrix.data());
    benchmark::DoNotOptimize(d.tool_bias_acceleration.data());
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_SimbodyModel)->Name("BM_SimbodyModel/lwr");

// ---------------------------------------------------------------------------------------------
KDL::Chain KdlChain() {
  const urdf::ModelInterfaceSharedPtr model = ReadUrdf();
  KDL::Chain chain;
  for (const urdf::JointConstSharedPtr& j : Chain(*model)) {
    const urdf::LinkConstSharedPtr link = model->getLink(j->child_link_name);
    const urdf::Vector3& p = j->parent_to_joint_origin_transform.position;
    const KDL::Frame tip(KDL::Vector(p.x, p.y, p.z));  // rpy = 0 in the LWR file
    KDL::RigidBodyInertia inertia;
    if (link->inertial) {
      const urdf::Inertial& in = *link->inertial;
      inertia = KDL::RigidBodyInertia(
          in.mass, KDL::Vector(in.origin.position.x, in.origin.position.y, in.origin.position.z),
          KDL::RotationalInertia(in.ixx, in.iyy, in.izz, in.ixy, in.ixz, in.iyz));
    }
    const KDL::Joint joint =
        j->type == urdf::Joint::FIXED
            ? KDL::Joint(j->name, KDL::Joint::Fixed)
            : KDL::Joint(j->name, tip.p, KDL::Vector(j->axis.x, j->axis.y, j->axis.z),
                         KDL::Joint::RotAxis);
    chain.addSegment(KDL::Segment(link->name, joint, tip, inertia));
  }
  return chain;
}

void BM_KdlDynamics(benchmark::State& state) {
  const KDL::Chain chain = KdlChain();
  KDL::ChainDynParam dyn(chain, KDL::Vector(0, 0, -9.81));
  KDL::ChainJntToJacSolver jac_solver(chain);
  KDL::JntArray q(7), qd(7), c(7), g(7);
  KDL::JntSpaceInertiaMatrix m(7);
  KDL::Jacobian jac(7);
  const Samples& s = RandomStates();
  auto tick = [&](int i) {
    q.data = s.q[i];
    qd.data = s.v[i];
    dyn.JntToMass(q, m);
    dyn.JntToCoriolis(q, qd, c);
    dyn.JntToGravity(q, g);
    jac_solver.JntToJac(q, jac);
  };
  tick(0);
  const mb::RobotDynamics ref = Reference(0);
  // KDL's Jacobian is the tool frame's (origin at the tool), rows linear then angular.
  const double err = std::max({(m.data - ref.mass_matrix).cwiseAbs().maxCoeff(),
                               (c.data - ref.coriolis).cwiseAbs().maxCoeff(),
                               (g.data - ref.gravity).cwiseAbs().maxCoeff(),
                               (jac.data.topRows(3) - ref.tool_jacobian).cwiseAbs().maxCoeff()});
  if (err > 1e-9)
    state.SkipWithError(("KDL and RobotModel disagree by " + std::to_string(err)).c_str());
  int i = 0;
  for (auto _ : state) {
    tick(i);
    benchmark::DoNotOptimize(m.data.data());
    benchmark::DoNotOptimize(jac.data.data());
    i = (i + 1) % kSamples;
  }
}
BENCHMARK(BM_KdlDynamics)->Name("BM_KdlDynamics/lwr");

}  // namespace

BENCHMARK_MAIN();
