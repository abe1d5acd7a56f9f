// SimbodyModel: the parsed URDF of a RobotModel → a Simbody MobilizedBody tree, and eq. (12), the
// station kinematics and the forward dynamics from Simbody's operators. This translation unit
// includes Simbody: it is compiled as C++17 without NDEBUG (dac_simbody_sources,
// systems/README.md). Never `using namespace SimTK` here (it breaks Eigen).
#include "dac/systems/multibody/simbody/simbody_model.h"

#include <Simbody.h>

#include <Eigen/Cholesky>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "dac/systems/multibody/internal/robot_model_access.h"
#include "dac/systems/multibody/internal/urdf_spec.h"

namespace dac::simbody {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using multibody::RobotDynamics;
using multibody::Station;
using multibody::Vector6d;

SimTK::Vec3 ToSimTK(const Vector3d& v) { return SimTK::Vec3(v.x(), v.y(), v.z()); }
Vector3d ToEigen(const SimTK::Vec3& v) { return Vector3d(v[0], v[1], v[2]); }

SimTK::Rotation ToSimTK(const Matrix3d& r) {
  SimTK::Mat33 m;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m(i, j) = r(i, j);
  return SimTK::Rotation(m, true);  // already orthonormal
}

SimTK::Transform ToSimTK(const Eigen::Isometry3d& x) {
  return SimTK::Transform(ToSimTK(Matrix3d(x.linear())), ToSimTK(Vector3d(x.translation())));
}

// A rotation whose column `col` (0: x, 2: z) is the unit vector `axis`.
Matrix3d AlignAxis(const Vector3d& axis, int col) {
  const Vector3d from = col == 0 ? Vector3d::UnitX() : Vector3d::UnitZ();
  return Eigen::Quaterniond::FromTwoVectors(from, axis).toRotationMatrix();
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// The model (constant after construction).
struct SimbodyModel::Impl {
  explicit Impl(multibody::RobotModel m) : robot(std::move(m)) {}

  multibody::RobotModel robot;
  Vector3d gravity = Vector3d::Zero();
  bool has_armature = false;

  SimTK::MultibodySystem system;
  SimTK::SimbodyMatterSubsystem matter{system};
  SimTK::GeneralForceSubsystem forces{system};
  SimTK::Force::Gravity gravity_force;
  SimTK::State default_state;

  int n() const { return robot.num_joints(); }
  int nb() const { return matter.getNumBodies(); }
};

// ---------------------------------------------------------------------------------------------
// The workspace: a State and the operators' buffers.
struct SimbodyWorkspace::Impl {
  explicit Impl(std::shared_ptr<const SimbodyModel::Impl> m)
      : model(std::move(m)),
        state(model->default_state),
        q(Eigen::VectorXd::Zero(model->n())),
        v(Eigen::VectorXd::Zero(model->n())),
        mobility_forces(model->n(), 0.0),
        body_forces(model->nb(), SimTK::SpatialVec(SimTK::Vec3(0), SimTK::Vec3(0))),
        coupling(model->n(), model->n()),
        accelerations(model->n()),
        llt(model->n()) {}

  std::shared_ptr<const SimbodyModel::Impl> model;
  SimTK::State state;
  Eigen::VectorXd q, v;  // what the state holds, once q_set / v_set
  bool q_set = false, v_set = false;

  SimTK::Matrix mass, jacobian;
  SimTK::Vector coriolis, gravity, mobility_forces, udot;
  SimTK::Vector_<SimTK::SpatialVec> body_forces, body_accelerations;
  const SimTK::Vector no_mobility_forces, no_udot;
  const SimTK::Vector_<SimTK::SpatialVec> no_body_forces;
  SimTK::Vector residual;         // f_inertial − f_applied at q̈ = 0
  Eigen::MatrixXd coupling;       // A + I_a
  Eigen::VectorXd accelerations;  // f_applied − f_inertial, then q̈
  Eigen::LLT<Eigen::MatrixXd> llt;
};

SimbodyWorkspace::SimbodyWorkspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
SimbodyWorkspace::SimbodyWorkspace(SimbodyWorkspace&&) noexcept = default;
SimbodyWorkspace& SimbodyWorkspace::operator=(SimbodyWorkspace&&) noexcept = default;
SimbodyWorkspace::~SimbodyWorkspace() = default;

// ---------------------------------------------------------------------------------------------
// The tree, from the RobotModel's parsed URDF.
SimbodyModel::SimbodyModel(multibody::RobotModel model, const SimbodyModelOptions& options) {
  auto impl = std::make_shared<Impl>(std::move(model));
  Impl& m = *impl;
  const multibody::internal::UrdfSpec& spec = multibody::internal::RobotModelAccess::Spec(m.robot);
  m.gravity = options.gravity.value_or(m.robot.gravity());
  if (!m.gravity.allFinite())
    throw std::invalid_argument("SimbodyModel: options.gravity is not finite");
  m.has_armature = m.robot.armature().size() != 0 && m.robot.armature().maxCoeff() > 0.0;

  // Link i becomes MobilizedBody i (the root is Ground); the movable joints are numbered in link
  // order, as RobotModel numbers them.
  std::vector<SimTK::MobilizedBody> mobods;
  mobods.reserve(spec.links.size());
  mobods.push_back(m.matter.Ground());
  std::vector<int> dof_body;
  for (std::size_t i = 1; i < spec.links.size(); ++i) {
    const multibody::internal::LinkSpec& l = spec.links[i];
    const multibody::internal::JointSpec& j = spec.joints[l.parent_joint];
    const double mass = l.has_mass ? l.mass : 0.0;
    const Vector3d com = l.has_mass ? l.com : Vector3d::Zero();
    const Matrix3d inertia_c = l.has_mass ? l.inertia : Matrix3d::Zero();
    // About the body origin: I_o = I_c + m (|c|² 1 − c cᵀ).
    const Matrix3d i_bo =
        inertia_c + mass * (com.squaredNorm() * Matrix3d::Identity() - com * com.transpose());
    const SimTK::Inertia inertia(SimTK::Vec3(i_bo(0, 0), i_bo(1, 1), i_bo(2, 2)),
                                 SimTK::Vec3(i_bo(0, 1), i_bo(0, 2), i_bo(1, 2)));
    const SimTK::Body::Rigid body(SimTK::MassProperties(mass, ToSimTK(com), inertia));
    SimTK::MobilizedBody& parent = mobods[static_cast<std::size_t>(j.parent_link)];
    if (j.kind == multibody::internal::JointKind::kFixed) {
      mobods.push_back(
          SimTK::MobilizedBody::Weld(parent, ToSimTK(j.origin), body, SimTK::Transform()));
    } else {
      const bool prismatic = j.info.type == multibody::JointType::kPrismatic;
      // Pin turns about the z axes of its frames F (in the parent) and M (in the child), Slider
      // moves along x: align that axis with the URDF axis. The child frame is the joint frame.
      const Matrix3d r_bm = AlignAxis(j.info.axis, prismatic ? 0 : 2);
      Eigen::Isometry3d x_pf = j.origin;
      x_pf.linear() = j.origin.linear() * r_bm;
      Eigen::Isometry3d x_bm = Eigen::Isometry3d::Identity();
      x_bm.linear() = r_bm;
      if (prismatic)
        mobods.push_back(SimTK::MobilizedBody::Slider(parent, ToSimTK(x_pf), body, ToSimTK(x_bm)));
      else
        mobods.push_back(SimTK::MobilizedBody::Pin(parent, ToSimTK(x_pf), body, ToSimTK(x_bm)));
      dof_body.push_back(static_cast<int>(i));
    }
    if (int(mobods.back().getMobilizedBodyIndex()) != static_cast<int>(i))
      throw std::logic_error("SimbodyModel: Simbody numbered link '" + l.name +
                             "' differently from the link order");
  }
  m.gravity_force = SimTK::Force::Gravity(m.forces, m.matter, ToSimTK(m.gravity));

  // Topology once, here; workspaces copy the default state realized through Instance.
  m.system.realizeTopology();
  m.default_state = m.system.getDefaultState();
  m.system.realizeModel(m.default_state);
  m.system.realize(m.default_state, SimTK::Stage::Instance);
  if (static_cast<int>(dof_body.size()) != m.n())
    throw std::logic_error("SimbodyModel: the tree has " + std::to_string(dof_body.size()) +
                           " mobilities, the model " + std::to_string(m.n()) + " joints");
  for (int k = 0; k < m.n(); ++k) {
    const SimTK::MobilizedBody& mb =
        m.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(dof_body[static_cast<std::size_t>(k)]));
    if (int(mb.getFirstUIndex(m.default_state)) != k ||
        int(mb.getFirstQIndex(m.default_state)) != k)
      throw std::logic_error("SimbodyModel: Simbody numbered joint '" +
                             m.robot.joints()[static_cast<std::size_t>(k)].name +
                             "' differently from the depth-first order");
  }
  impl_ = std::move(impl);
}

const multibody::RobotModel& SimbodyModel::robot_model() const { return impl_->robot; }
int SimbodyModel::num_joints() const { return impl_->n(); }
const Eigen::Vector3d& SimbodyModel::gravity() const { return impl_->gravity; }

SimbodyWorkspace SimbodyModel::MakeWorkspace() const {
  return SimbodyWorkspace(std::make_unique<SimbodyWorkspace::Impl>(impl_));
}

// ---------------------------------------------------------------------------------------------
// The computations.
namespace {

using Ws = SimbodyWorkspace::Impl;
using Model = SimbodyModel::Impl;

[[noreturn]] void Fail(const char* fn, const std::string& what) {
  throw std::invalid_argument(std::string("SimbodyModel::") + fn + ": " + what);
}

void CheckVector(const char* fn, const char* what, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Model& m) {
  if (x.size() != m.n())
    Fail(fn, std::string(what) + " has size " + std::to_string(x.size()) + ", model '" +
                 m.robot.name() + "' has " + std::to_string(m.n()) + " joints");
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      Fail(fn, std::string(what) + "[" + std::to_string(i) + "] is not finite");
}

void CheckStation(const char* fn, const Station& s, const Model& m) {
  if (s.link < 0 || s.link >= m.nb())
    Fail(fn, "station link index " + std::to_string(s.link) + " out of range [0, " +
                 std::to_string(m.nb()) + ")");
  if (!s.point.allFinite()) Fail(fn, "station point is not finite");
}

Ws& Check(const char* fn, SimbodyWorkspace::Impl* ws, const Model* m) {
  if (ws == nullptr) Fail(fn, "workspace was moved from");
  if (ws->model.get() != m) Fail(fn, "workspace was made by another SimbodyModel");
  return *ws;
}

// Writes q (and q̇) into the state only when they changed: updQ/updU invalidate the realized
// stages from Position (Velocity) on.
void SetPositions(Ws& ws, const Eigen::Ref<const Eigen::VectorXd>& q) {
  if (ws.q_set && q == ws.q) return;
  ws.q = q;
  SimTK::Vector& sq = ws.state.updQ();
  for (int k = 0; k < ws.model->n(); ++k) sq[k] = q[k];
  ws.q_set = true;
}

void SetVelocities(Ws& ws, const Eigen::Ref<const Eigen::VectorXd>& v) {
  if (ws.v_set && v == ws.v) return;
  ws.v = v;
  SimTK::Vector& su = ws.state.updU();
  for (int k = 0; k < ws.model->n(); ++k) su[k] = v[k];
  ws.v_set = true;
}

}  // namespace

void SimbodyModel::ComputeDynamics(SimbodyWorkspace& ws_h,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v, const Station& s,
                                   RobotDynamics& out) const {
  const Model& m = *impl_;
  Ws& ws = Check("ComputeDynamics", ws_h.impl_.get(), &m);
  CheckVector("ComputeDynamics", "q", q, m);
  CheckVector("ComputeDynamics", "v", v, m);
  CheckStation("ComputeDynamics", s, m);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  m.system.realize(ws.state, SimTK::Stage::Velocity);
  const int n = m.n();
  if (out.num_joints() != n) out.Resize(n);

  m.matter.calcM(ws.state, ws.mass);  // A(q), eq. (12)
  // b(q, q̇): the generalized force that q̈ = 0 needs with nothing applied, eq. (12).
  m.matter.calcResidualForceIgnoringConstraints(ws.state, ws.no_mobility_forces, ws.no_body_forces,
                                                ws.no_udot, ws.coriolis);
  // g(q) = −Jᵀ F_g: Force::Gravity's body forces mapped to the joints, eq. (12).
  m.matter.multiplyBySystemJacobianTranspose(ws.state, m.gravity_force.getBodyForces(ws.state),
                                             ws.gravity);
  const SimTK::MobilizedBodyIndex body(s.link);
  const SimTK::Vec3 point = ToSimTK(s.point);
  m.matter.calcStationJacobian(ws.state, body, point, ws.jacobian);
  const SimTK::Vec3 bias = m.matter.calcBiasForStationJacobian(ws.state, body, point);
  const SimTK::MobilizedBody& mb = m.matter.getMobilizedBody(body);
  for (int r = 0; r < n; ++r) {
    for (int c = 0; c < n; ++c) out.mass_matrix(r, c) = ws.mass(r, c);
    out.coriolis[r] = ws.coriolis[r];
    out.gravity[r] = -ws.gravity[r];
    for (int k = 0; k < 3; ++k) out.tool_jacobian(k, r) = ws.jacobian(k, r);
  }
  out.mass_matrix.diagonal() += m.robot.armature();  // rotor inertia reflected through the gear
  out.tool_position = ToEigen(mb.findStationLocationInGround(ws.state, point));
  out.tool_velocity = ToEigen(mb.findStationVelocityInGround(ws.state, point));
  out.tool_bias_acceleration = ToEigen(bias);
}

void SimbodyModel::ComputeDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   RobotDynamics& out) const {
  ComputeDynamics(ws, q, v, impl_->robot.tool(), out);
}

Eigen::Vector3d SimbodyModel::StationPosition(SimbodyWorkspace& ws_h,
                                              const Eigen::Ref<const Eigen::VectorXd>& q,
                                              const Station& s) const {
  const Model& m = *impl_;
  Ws& ws = Check("StationPosition", ws_h.impl_.get(), &m);
  CheckVector("StationPosition", "q", q, m);
  CheckStation("StationPosition", s, m);
  SetPositions(ws, q);
  m.system.realize(ws.state, SimTK::Stage::Position);
  return ToEigen(m.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(s.link))
                     .findStationLocationInGround(ws.state, ToSimTK(s.point)));
}

void SimbodyModel::ForwardDynamics(SimbodyWorkspace& ws_h,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau,
                                   const Eigen::Ref<const Eigen::VectorXd>& damping,
                                   const Vector6d& tool_wrench,
                                   Eigen::Ref<Eigen::VectorXd> qdd) const {
  const Model& m = *impl_;
  Ws& ws = Check("ForwardDynamics", ws_h.impl_.get(), &m);
  CheckVector("ForwardDynamics", "q", q, m);
  CheckVector("ForwardDynamics", "v", v, m);
  CheckVector("ForwardDynamics", "tau", tau, m);
  CheckVector("ForwardDynamics", "damping", damping, m);
  if (!tool_wrench.allFinite()) Fail("ForwardDynamics", "tool_wrench is not finite");
  if (qdd.size() != m.n())
    Fail("ForwardDynamics",
         "qdd has size " + std::to_string(qdd.size()) + ", needs " + std::to_string(m.n()));
  SetPositions(ws, q);
  SetVelocities(ws, v);
  const int n = m.n();
  // Applied: τ − D q̇ at the mobilities, Force::Gravity and the tool wrench, shifted from the tool
  // station to the body origin, as body forces.
  m.system.realize(ws.state, SimTK::Stage::Dynamics);
  for (int k = 0; k < n; ++k) ws.mobility_forces[k] = tau[k] - damping[k] * v[k];
  const SimTK::Vector_<SimTK::SpatialVec>& weights = m.gravity_force.getBodyForces(ws.state);
  for (int i = 0; i < m.nb(); ++i) ws.body_forces[i] = weights[i];
  const Station& tool = m.robot.tool();
  const SimTK::MobilizedBody& mb = m.matter.getMobilizedBody(SimTK::MobilizedBodyIndex(tool.link));
  const SimTK::Vec3 r = mb.getBodyRotation(ws.state) * ToSimTK(tool.point);
  const SimTK::Vec3 f = ToSimTK(Vector3d(tool_wrench.tail<3>()));
  const SimTK::Vec3 t = ToSimTK(Vector3d(tool_wrench.head<3>()));
  ws.body_forces[tool.link] += SimTK::SpatialVec(t + r % f, f);
  if (!m.has_armature) {
    // Eq. (12) solved for q̈ by Simbody's articulated-body recursion, O(n).
    m.matter.calcAccelerationIgnoringConstraints(ws.state, ws.mobility_forces, ws.body_forces,
                                                 ws.udot, ws.body_accelerations);
    for (int k = 0; k < n; ++k) qdd[k] = ws.udot[k];
    return;
  }
  // With armature I_a the rotor inertias are outside Simbody's bodies: eq. (12) becomes
  // (A + I_a) q̈ = f_applied − f_inertial. Simbody gives A (calcM, no articulated-body inertias
  // needed) and the right-hand side as minus the residual of q̈ = 0 (inverse dynamics, O(n)).
  m.matter.calcM(ws.state, ws.mass);
  m.matter.calcResidualForceIgnoringConstraints(ws.state, ws.mobility_forces, ws.body_forces,
                                                ws.no_udot, ws.residual);
  const Eigen::VectorXd& armature = m.robot.armature();
  for (int col = 0; col < n; ++col) {
    for (int row = 0; row < n; ++row) ws.coupling(row, col) = ws.mass(row, col);
    ws.coupling(col, col) += armature[col];
    ws.accelerations[col] = -ws.residual[col];
  }
  ws.llt.compute(ws.coupling);
  qdd = ws.llt.solve(ws.accelerations);
}

void SimbodyModel::ForwardDynamics(SimbodyWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v,
                                   const Eigen::Ref<const Eigen::VectorXd>& tau,
                                   const Vector6d& tool_wrench,
                                   Eigen::Ref<Eigen::VectorXd> qdd) const {
  ForwardDynamics(ws, q, v, tau, impl_->robot.joint_damping(), tool_wrench, qdd);
}

double SimbodyModel::KineticEnergy(SimbodyWorkspace& ws_h,
                                   const Eigen::Ref<const Eigen::VectorXd>& q,
                                   const Eigen::Ref<const Eigen::VectorXd>& v) const {
  const Model& m = *impl_;
  Ws& ws = Check("KineticEnergy", ws_h.impl_.get(), &m);
  CheckVector("KineticEnergy", "q", q, m);
  CheckVector("KineticEnergy", "v", v, m);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  m.system.realize(ws.state, SimTK::Stage::Velocity);
  double rotors = 0.0;
  for (int k = 0; k < m.n(); ++k) rotors += 0.5 * m.robot.armature()[k] * v[k] * v[k];
  return m.system.calcKineticEnergy(ws.state) + rotors;
}

double SimbodyModel::PotentialEnergy(SimbodyWorkspace& ws_h,
                                     const Eigen::Ref<const Eigen::VectorXd>& q) const {
  const Model& m = *impl_;
  Ws& ws = Check("PotentialEnergy", ws_h.impl_.get(), &m);
  CheckVector("PotentialEnergy", "q", q, m);
  SetPositions(ws, q);
  m.system.realize(ws.state, SimTK::Stage::Position);
  return m.gravity_force.getPotentialEnergy(ws.state);
}

}  // namespace dac::simbody
