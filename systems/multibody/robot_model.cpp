// RobotModel: URDF (internal/urdf_spec) → the model's body table, and the kinematics (poses,
// velocities, Coriolis accelerations), A, b, g and the Jacobians by own recursions in world
// coordinates. No Simbody here: the Simbody tree built from the same parsed URDF is dac::simbody's
// (systems/multibody/simbody/).
#include "dac/systems/multibody/robot_model.h"

#include <Eigen/Cholesky>
#include <cmath>
#include <fstream>
#include <sstream>

#include "dac/systems/multibody/internal/robot_model_access.h"
#include "dac/systems/multibody/internal/urdf_spec.h"

namespace dac::multibody {
namespace {

using Eigen::Matrix3d;
using Eigen::Vector3d;

}  // namespace

// ---------------------------------------------------------------------------------------------
// The model (constant after construction).
struct RobotModel::Impl {
  // One per link, in the depth-first link order of the URDF spec (0: the root, the world).
  struct Body {
    int parent = -1;
    int dof = -1;  ///< joint number of the mobilizer, -1 for Ground and welds
    bool prismatic = false;
    Vector3d axis_b = Vector3d::UnitZ();  ///< joint axis in the body frame (through its origin)
    Matrix3d joint_rot = Matrix3d::Identity();  ///< body frame in the parent frame at q = 0
    Vector3d joint_pos = Vector3d::Zero();
    double mass = 0.0;
    Vector3d com_b = Vector3d::Zero();      ///< in the body frame
    Matrix3d inertia_b = Matrix3d::Zero();  ///< about the CoM, body-frame axes
    std::vector<int> dofs;                  ///< the joints that move this body, root first
  };

  std::string name;
  std::vector<JointInfo> joints;
  std::vector<std::string> link_names;
  std::vector<Body> bodies;
  std::vector<int> dof_body;  ///< body moved by joint j
  Eigen::VectorXd damping;
  Eigen::VectorXd armature;  ///< rotor inertia per joint, added to A's diagonal
  Vector3d gravity;
  Station tool;
  double total_mass = 0.0;
  internal::UrdfSpec spec;  ///< the parsed URDF the model was built from (dac::simbody reads it)

  int n() const { return static_cast<int>(joints.size()); }
  int nb() const { return static_cast<int>(bodies.size()); }
};

// ---------------------------------------------------------------------------------------------
// The workspace: every buffer the recursions write.
struct RobotWorkspace::Impl {
  std::shared_ptr<const RobotModel::Impl> model;
  Eigen::VectorXd q, v;
  bool kin_valid = false;  // world-frame body poses below match q
  bool vel_valid = false;  // body velocities and Coriolis accelerations match (q, v)
  bool composite_valid = false;

  // Per body, world frame.
  std::vector<Matrix3d> rot;      // R_GB
  Eigen::Matrix3Xd origin;        // o_B
  Eigen::Matrix3Xd axis;          // joint axis (unused for welds)
  Eigen::Matrix3Xd com;           // c_B
  std::vector<Matrix3d> inertia;  // about the CoM
  // Per body, world frame: angular velocity, velocity of the origin, and the accelerations both
  // have when q̈ = 0 (the Coriolis/centripetal part, Simbody's "total Coriolis acceleration").
  Eigen::Matrix3Xd omega, vel, alpha_bias, acc_bias;
  // Composite bodies (subtree of each body) about the world origin.
  Eigen::VectorXd c_mass;
  Eigen::Matrix3Xd c_first;         // Σ m c
  std::vector<Matrix3d> c_inertia;  // Σ (I_c + m (|c|² 1 − c cᵀ))
  // Subtree force and moment about the world origin: inertial (b) and gravity (g).
  Eigen::Matrix3Xd f_b, n_b, f_g, n_g;

  Eigen::MatrixXd mass;  // scratch A for ForwardDynamics
  Eigen::VectorXd bias, grav, rhs;
  Eigen::LLT<Eigen::MatrixXd> llt;

  explicit Impl(std::shared_ptr<const RobotModel::Impl> m) : model(std::move(m)), llt(model->n()) {
    const int n = model->n(), nb = model->nb();
    q.setZero(n);
    v.setZero(n);
    rot.assign(nb, Matrix3d::Identity());
    origin.setZero(3, nb);
    axis.setZero(3, nb);
    com.setZero(3, nb);
    omega.setZero(3, nb);
    vel.setZero(3, nb);
    alpha_bias.setZero(3, nb);
    acc_bias.setZero(3, nb);
    inertia.assign(nb, Matrix3d::Zero());
    c_mass.setZero(nb);
    c_first.setZero(3, nb);
    c_inertia.assign(nb, Matrix3d::Zero());
    f_b.setZero(3, nb);
    n_b.setZero(3, nb);
    f_g.setZero(3, nb);
    n_g.setZero(3, nb);
    mass.setZero(n, n);
    bias.setZero(n);
    grav.setZero(n);
    rhs.setZero(n);
  }
};

RobotWorkspace::RobotWorkspace(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RobotWorkspace::RobotWorkspace(RobotWorkspace&&) noexcept = default;
RobotWorkspace& RobotWorkspace::operator=(RobotWorkspace&&) noexcept = default;
RobotWorkspace::~RobotWorkspace() = default;

// ---------------------------------------------------------------------------------------------
// Loading.
RobotModel::RobotModel(std::shared_ptr<const Impl> impl) : impl_(std::move(impl)) {}

RobotModel RobotModel::FromUrdfFile(const std::string& path, const RobotModelOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("RobotModel::FromUrdfFile: cannot open '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return FromUrdfString(text.str(), options, path);
}

RobotModel RobotModel::FromUrdfString(const std::string& urdf_xml, const RobotModelOptions& options,
                                      const std::string& source_name) {
  auto impl = std::make_shared<Impl>();
  Impl& m = *impl;
  m.spec = internal::ParseUrdf(urdf_xml, source_name);
  const internal::UrdfSpec& spec = m.spec;
  m.name = spec.name;
  if (!options.gravity.allFinite())
    throw std::invalid_argument("RobotModel: options.gravity is not finite");
  m.gravity = options.gravity;

  // Bodies in link order (link i is body i; the root, body 0, is the world).
  m.bodies.resize(spec.links.size());
  for (std::size_t i = 0; i < spec.links.size(); ++i) {
    const internal::LinkSpec& l = spec.links[i];
    m.link_names.push_back(l.name);
    if (i == 0) continue;  // the root is the world
    Impl::Body& b = m.bodies[i];
    const internal::JointSpec& j = spec.joints[l.parent_joint];
    b.parent = j.parent_link;
    b.joint_rot = j.origin.linear();
    b.joint_pos = j.origin.translation();
    if (l.has_mass) {
      b.mass = l.mass;
      b.com_b = l.com;
      b.inertia_b = l.inertia;
    }
    if (j.kind == internal::JointKind::kMovable) {
      b.dof = m.n();
      b.prismatic = j.info.type == JointType::kPrismatic;
      b.axis_b = j.info.axis;
      m.joints.push_back(j.info);
      m.dof_body.push_back(static_cast<int>(i));
    }
    b.dofs = m.bodies[b.parent].dofs;
    if (b.dof >= 0) b.dofs.push_back(b.dof);
    m.total_mass += b.mass;
  }

  const int n = m.n();
  if (options.joint_damping.size() != 0) {
    if (options.joint_damping.size() != n)
      throw std::invalid_argument("RobotModel: options.joint_damping has size " +
                                  std::to_string(options.joint_damping.size()) + ", model '" +
                                  m.name + "' has " + std::to_string(n) + " joints");
    if (!options.joint_damping.allFinite() || options.joint_damping.minCoeff() < 0.0)
      throw std::invalid_argument("RobotModel: options.joint_damping must be finite and >= 0");
    m.damping = options.joint_damping;
    for (int k = 0; k < n; ++k) m.joints[k].damping = m.damping[k];
  } else {
    m.damping.resize(n);
    for (int k = 0; k < n; ++k) m.damping[k] = m.joints[k].damping;
  }
  m.armature.setZero(n);
  if (options.armature.size() != 0) {
    if (options.armature.size() != n)
      throw std::invalid_argument("RobotModel: options.armature has size " +
                                  std::to_string(options.armature.size()) + ", model '" + m.name +
                                  "' has " + std::to_string(n) + " joints");
    for (int k = 0; k < n; ++k) {
      if (!std::isfinite(options.armature[k]) || options.armature[k] < 0.0)
        throw std::invalid_argument("RobotModel: options.armature[" + std::to_string(k) +
                                    "] = " + std::to_string(options.armature[k]) + " (joint '" +
                                    m.joints[k].name + "') must be finite and >= 0");
    }
    m.armature = options.armature;
  }

  RobotModel model(impl);
  std::string tool_link = options.tool_link;
  if (tool_link.empty()) {
    tool_link = m.link_names.back();
    for (const auto& ln : m.link_names)
      if (ln == "tool") tool_link = ln;
  }
  if (!options.tool_point.allFinite())
    throw std::invalid_argument("RobotModel: options.tool_point is not finite");
  impl->tool = model.MakeStation(tool_link, options.tool_point);
  return model;
}

// ---------------------------------------------------------------------------------------------
// Queries.
const std::string& RobotModel::name() const { return impl_->name; }
int RobotModel::num_joints() const { return impl_->n(); }
const std::vector<JointInfo>& RobotModel::joints() const { return impl_->joints; }
std::vector<std::string> RobotModel::joint_names() const {
  std::vector<std::string> names;
  for (const auto& j : impl_->joints) names.push_back(j.name);
  return names;
}
const std::vector<std::string>& RobotModel::link_names() const { return impl_->link_names; }

namespace {
template <typename F>
Eigen::VectorXd Collect(const std::vector<JointInfo>& joints, F f) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(joints.size()));
  for (std::size_t k = 0; k < joints.size(); ++k) out[static_cast<Eigen::Index>(k)] = f(joints[k]);
  return out;
}
}  // namespace

Eigen::VectorXd RobotModel::position_lower_limits() const {
  return Collect(impl_->joints, [](const JointInfo& j) { return j.lower; });
}
Eigen::VectorXd RobotModel::position_upper_limits() const {
  return Collect(impl_->joints, [](const JointInfo& j) { return j.upper; });
}
Eigen::VectorXd RobotModel::velocity_limits() const {
  return Collect(impl_->joints, [](const JointInfo& j) { return j.velocity_limit; });
}
Eigen::VectorXd RobotModel::effort_limits() const {
  return Collect(impl_->joints, [](const JointInfo& j) { return j.effort_limit; });
}
const Eigen::VectorXd& RobotModel::joint_damping() const { return impl_->damping; }
const Eigen::VectorXd& RobotModel::armature() const { return impl_->armature; }
const Eigen::Vector3d& RobotModel::gravity() const { return impl_->gravity; }
const Station& RobotModel::tool() const { return impl_->tool; }
double RobotModel::total_mass() const { return impl_->total_mass; }

int RobotModel::FindLink(std::string_view link_name) const {
  const auto& names = impl_->link_names;
  for (std::size_t i = 0; i < names.size(); ++i)
    if (names[i] == link_name) return static_cast<int>(i);
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw std::invalid_argument("RobotModel '" + impl_->name + "': unknown frame '" +
                              std::string(link_name) + "' (links: " + known + ")");
}

Station RobotModel::MakeStation(std::string_view link_name, const Eigen::Vector3d& point) const {
  return Station{FindLink(link_name), point};
}

RobotWorkspace RobotModel::MakeWorkspace() const {
  return RobotWorkspace(std::make_unique<RobotWorkspace::Impl>(impl_));
}

// ---------------------------------------------------------------------------------------------
// The computations.
namespace {

using Ws = RobotWorkspace::Impl;
using Model = RobotModel::Impl;

[[noreturn]] void Fail(const char* fn, const std::string& what) {
  throw std::invalid_argument(std::string("RobotModel::") + fn + ": " + what);
}

void CheckVector(const char* fn, const char* what, const Eigen::Ref<const Eigen::VectorXd>& x,
                 const Model& m) {
  if (x.size() != m.n())
    Fail(fn, std::string(what) + " has size " + std::to_string(x.size()) + ", model '" + m.name +
                 "' has " + std::to_string(m.n()) + " joints");
  for (Eigen::Index i = 0; i < x.size(); ++i)
    if (!std::isfinite(x[i]))
      Fail(fn, std::string(what) + "[" + std::to_string(i) + "] is not finite");
}

void CheckOutput(const char* fn, const char* what, Eigen::Index rows, Eigen::Index cols,
                 Eigen::Index want_rows, Eigen::Index want_cols) {
  if (rows != want_rows || cols != want_cols)
    Fail(fn, std::string(what) + " is " + std::to_string(rows) + "x" + std::to_string(cols) +
                 ", needs " + std::to_string(want_rows) + "x" + std::to_string(want_cols));
}

void CheckStation(const char* fn, const Station& s, const Model& m) {
  if (s.link < 0 || s.link >= m.nb())
    Fail(fn, "station link index " + std::to_string(s.link) + " out of range [0, " +
                 std::to_string(m.nb()) + ")");
  if (!s.point.allFinite()) Fail(fn, "station point is not finite");
}

Ws& Check(const char* fn, const RobotWorkspace::Impl* ws, const Model* m) {
  if (ws == nullptr) Fail(fn, "workspace was moved from");
  if (ws->model.get() != m) Fail(fn, "workspace was made by another RobotModel");
  return *const_cast<Ws*>(ws);
}

// Sets q and, when it changed, the world-frame body poses by the forward recursion (bodies are in
// depth-first order, so a parent comes before its children): R_B = R_P R_J(q), o_B = o_P + R_P p_J
// (+ R_P R_J a q for a slider).
void SetPositions(Ws& ws, const Eigen::Ref<const Eigen::VectorXd>& q) {
  const Model& m = *ws.model;
  if (ws.kin_valid && q == ws.q) return;
  ws.q = q;
  ws.kin_valid = false;
  ws.vel_valid = false;
  ws.composite_valid = false;
  for (int i = 1; i < m.nb(); ++i) {
    const Model::Body& b = m.bodies[i];
    const Matrix3d& r_p = ws.rot[b.parent];
    const Vector3d o_p = ws.origin.col(b.parent);
    Matrix3d& r = ws.rot[i];
    r.noalias() = r_p * b.joint_rot;
    Vector3d offset = b.joint_pos;
    if (b.dof >= 0) {
      if (b.prismatic) {
        offset.noalias() += b.joint_rot * (q[b.dof] * b.axis_b);
      } else {
        const Matrix3d turn = Eigen::AngleAxisd(q[b.dof], b.axis_b).toRotationMatrix();
        r = r * turn;  // the joint frame turns about its axis: R_B = R_P R_J Rot(a, q)
      }
    }
    ws.origin.col(i).noalias() = o_p + r_p * offset;
    ws.axis.col(i).noalias() = r * b.axis_b;
    ws.com.col(i).noalias() = ws.origin.col(i) + r * b.com_b;
    ws.inertia[i].noalias() = r * b.inertia_b * r.transpose();
  }
  ws.kin_valid = true;
}

// Sets q̇ and, when it (or q) changed, the body velocities and Coriolis accelerations by the
// forward recursion. With r = o_B − o_P and the joint rate q̇ₖ along the world axis a:
//   revolute  ω_B = ω_P + a q̇ₖ,  v_B = v_P + ω_P × r,
//             α_B = α_P + ω_P × a q̇ₖ,  a_B = a_P + α_P × r + ω_P × (ω_P × r);
//   prismatic ω_B = ω_P,  v_B = v_P + ω_P × r + a q̇ₖ,
//             α_B = α_P,  a_B = a_P + α_P × r + ω_P × (ω_P × r) + 2 ω_P × a q̇ₖ
// (the accelerations are those at q̈ = 0; a welded body is a revolute one with q̇ₖ = 0).
void SetVelocities(Ws& ws, const Eigen::Ref<const Eigen::VectorXd>& v) {
  const Model& m = *ws.model;
  if (ws.vel_valid && v == ws.v) return;
  ws.v = v;
  for (int i = 1; i < m.nb(); ++i) {
    const Model::Body& b = m.bodies[i];
    const int p = b.parent;
    const Vector3d w_p = ws.omega.col(p);
    const Vector3d r = ws.origin.col(i) - ws.origin.col(p);
    const Vector3d w_x_r = w_p.cross(r);
    Vector3d w = w_p, vel = ws.vel.col(p) + w_x_r, alpha = ws.alpha_bias.col(p);
    Vector3d acc = ws.acc_bias.col(p) + alpha.cross(r) + w_p.cross(w_x_r);
    if (b.dof >= 0) {
      const Vector3d rate = ws.axis.col(i) * v[b.dof];
      if (b.prismatic) {
        vel += rate;
        acc += 2.0 * w_p.cross(rate);
      } else {
        w += rate;
        alpha += w_p.cross(rate);
      }
    }
    ws.omega.col(i) = w;
    ws.vel.col(i) = vel;
    ws.alpha_bias.col(i) = alpha;
    ws.acc_bias.col(i) = acc;
  }
  ws.vel_valid = true;
}

// Motion subspace of joint k about the world origin: s = (ω, v_O) per unit joint rate.
inline void JointTwist(const Ws& ws, const Model& m, int k, Vector3d& w, Vector3d& vo) {
  const int i = m.dof_body[k];
  const Model::Body& b = m.bodies[i];
  if (b.prismatic) {
    w.setZero();
    vo = ws.axis.col(i);
  } else {
    w = ws.axis.col(i);
    vo = ws.origin.col(i).cross(w);  // the axis passes through the body origin
  }
}

// Composite rigid body algorithm (world frame, about the world origin): A(q).
void ComputeMassMatrix(Ws& ws, Eigen::Ref<Eigen::MatrixXd> a) {
  const Model& m = *ws.model;
  if (!ws.composite_valid) {
    for (int i = m.nb() - 1; i >= 1; --i) {
      const Model::Body& b = m.bodies[i];
      const Eigen::Vector3d c = ws.com.col(i);
      ws.c_mass[i] = b.mass;
      ws.c_first.col(i) = b.mass * c;
      ws.c_inertia[i] =
          ws.inertia[i] + b.mass * (c.squaredNorm() * Matrix3d::Identity() - c * c.transpose());
    }
    for (int i = m.nb() - 1; i >= 1; --i) {
      const int p = m.bodies[i].parent;
      if (p <= 0) continue;
      ws.c_mass[p] += ws.c_mass[i];
      ws.c_first.col(p) += ws.c_first.col(i);
      ws.c_inertia[p] += ws.c_inertia[i];
    }
    ws.composite_valid = true;
  }
  a.setZero();
  for (int j = 0; j < m.n(); ++j) {
    const int i = m.dof_body[j];
    Vector3d w, vo;
    JointTwist(ws, m, j, w, vo);
    const Vector3d h = ws.c_first.col(i);
    // Momentum of the composite body i moving with s_j: K = I_O ω + h × v_O, L = m v_O − h × ω.
    const Vector3d k_ang = ws.c_inertia[i] * w + h.cross(vo);
    const Vector3d l_lin = ws.c_mass[i] * vo - h.cross(w);
    for (int r : m.bodies[i].dofs) {
      Vector3d wr, vr;
      JointTwist(ws, m, r, wr, vr);
      const double x = wr.dot(k_ang) + vr.dot(l_lin);
      a(r, j) = x;
      a(j, r) = x;
    }
  }
  a.diagonal() += m.armature;  // rotor inertia reflected through the gear
}

// Newton–Euler with q̈ = 0: b(q, q̇) from the body velocities and Coriolis accelerations,
// and g(q). Either output may be skipped (null).
void ComputeBiasAndGravity(Ws& ws, Eigen::VectorXd* b_out, Eigen::VectorXd* g_out,
                           Eigen::Ref<Eigen::VectorXd>* b_ref, Eigen::Ref<Eigen::VectorXd>* g_ref) {
  const Model& m = *ws.model;
  const bool want_b = b_out != nullptr || b_ref != nullptr;
  const bool want_g = g_out != nullptr || g_ref != nullptr;
  for (int i = 1; i < m.nb(); ++i) {
    const Model::Body& b = m.bodies[i];
    const Vector3d c = ws.com.col(i);
    if (want_b) {
      const Vector3d w = ws.omega.col(i);
      const Vector3d alpha = ws.alpha_bias.col(i);
      const Vector3d r = c - ws.origin.col(i);
      const Vector3d a_c = ws.acc_bias.col(i) + alpha.cross(r) + w.cross(w.cross(r));
      const Vector3d f = b.mass * a_c;
      const Vector3d n_c = ws.inertia[i] * alpha + w.cross(ws.inertia[i] * w);
      ws.f_b.col(i) = f;
      ws.n_b.col(i) = n_c + c.cross(f);
    }
    if (want_g) {
      const Vector3d f = -b.mass * m.gravity;  // the force that holds the body up
      ws.f_g.col(i) = f;
      ws.n_g.col(i) = c.cross(f);
    }
  }
  for (int i = m.nb() - 1; i >= 1; --i) {
    const int p = m.bodies[i].parent;
    if (p <= 0) continue;
    if (want_b) {
      ws.f_b.col(p) += ws.f_b.col(i);
      ws.n_b.col(p) += ws.n_b.col(i);
    }
    if (want_g) {
      ws.f_g.col(p) += ws.f_g.col(i);
      ws.n_g.col(p) += ws.n_g.col(i);
    }
  }
  for (int k = 0; k < m.n(); ++k) {
    const int i = m.dof_body[k];
    Vector3d w, vo;
    JointTwist(ws, m, k, w, vo);
    if (want_b) {
      const double x = w.dot(ws.n_b.col(i)) + vo.dot(ws.f_b.col(i));
      if (b_out) (*b_out)[k] = x;
      if (b_ref) (*b_ref)[k] = x;
    }
    if (want_g) {
      const double x = w.dot(ws.n_g.col(i)) + vo.dot(ws.f_g.col(i));
      if (g_out) (*g_out)[k] = x;
      if (g_ref) (*g_ref)[k] = x;
    }
  }
}

Vector3d StationWorld(const Ws& ws, const Station& s) {
  if (s.link == 0) return s.point;
  return ws.origin.col(s.link) + ws.rot[s.link] * s.point;
}

// Rows 0-2 angular, 3-5 linear (or only the linear rows into a 3×n matrix when `spatial` is
// false).
template <typename Out>
void FillJacobian(const Ws& ws, const Station& s, bool spatial, Out& jac) {
  const Model& m = *ws.model;
  jac.setZero();
  const Vector3d p = StationWorld(ws, s);
  const int row = spatial ? 3 : 0;
  for (int k : m.bodies[s.link].dofs) {
    const int i = m.dof_body[k];
    const Vector3d a = ws.axis.col(i);
    if (m.bodies[i].prismatic) {
      jac.template block<3, 1>(row, k) = a;
    } else {
      if (spatial) jac.template block<3, 1>(0, k) = a;
      jac.template block<3, 1>(row, k) = a.cross(p - ws.origin.col(i));
    }
  }
}

Vector3d StationVel(const Ws& ws, const Station& s) {
  if (s.link == 0) return Vector3d::Zero();
  const Vector3d r = ws.rot[s.link] * s.point;
  return ws.vel.col(s.link) + ws.omega.col(s.link).cross(r);
}

Vector3d StationBias(const Ws& ws, const Station& s) {
  if (s.link == 0) return Vector3d::Zero();
  const Vector3d w = ws.omega.col(s.link);
  const Vector3d r = ws.rot[s.link] * s.point;
  return ws.acc_bias.col(s.link) + ws.alpha_bias.col(s.link).cross(r) + w.cross(w.cross(r));
}

}  // namespace

Eigen::Isometry3d RobotModel::LinkPose(RobotWorkspace& ws_h,
                                       const Eigen::Ref<const Eigen::VectorXd>& q, int link) const {
  Ws& ws = Check("LinkPose", ws_h.impl_.get(), impl_.get());
  CheckVector("LinkPose", "q", q, *impl_);
  CheckStation("LinkPose", Station{link, Vector3d::Zero()}, *impl_);
  SetPositions(ws, q);
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  x.linear() = ws.rot[link];
  x.translation() = ws.origin.col(link);
  return x;
}

Eigen::Vector3d RobotModel::StationPosition(RobotWorkspace& ws_h,
                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Station& s) const {
  Ws& ws = Check("StationPosition", ws_h.impl_.get(), impl_.get());
  CheckVector("StationPosition", "q", q, *impl_);
  CheckStation("StationPosition", s, *impl_);
  SetPositions(ws, q);
  return StationWorld(ws, s);
}

Eigen::Vector3d RobotModel::StationVelocity(RobotWorkspace& ws_h,
                                            const Eigen::Ref<const Eigen::VectorXd>& q,
                                            const Eigen::Ref<const Eigen::VectorXd>& v,
                                            const Station& s) const {
  Ws& ws = Check("StationVelocity", ws_h.impl_.get(), impl_.get());
  CheckVector("StationVelocity", "q", q, *impl_);
  CheckVector("StationVelocity", "v", v, *impl_);
  CheckStation("StationVelocity", s, *impl_);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  return StationVel(ws, s);
}

void RobotModel::StationJacobian(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Station& s, Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  Ws& ws = Check("StationJacobian", ws_h.impl_.get(), impl_.get());
  CheckVector("StationJacobian", "q", q, *impl_);
  CheckStation("StationJacobian", s, *impl_);
  CheckOutput("StationJacobian", "jacobian", jacobian.rows(), jacobian.cols(), 3, impl_->n());
  SetPositions(ws, q);
  FillJacobian(ws, s, false, jacobian);
}

void RobotModel::SpatialJacobian(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Station& s, Eigen::Ref<Eigen::MatrixXd> jacobian) const {
  Ws& ws = Check("SpatialJacobian", ws_h.impl_.get(), impl_.get());
  CheckVector("SpatialJacobian", "q", q, *impl_);
  CheckStation("SpatialJacobian", s, *impl_);
  CheckOutput("SpatialJacobian", "jacobian", jacobian.rows(), jacobian.cols(), 6, impl_->n());
  SetPositions(ws, q);
  FillJacobian(ws, s, true, jacobian);
}

Eigen::Vector3d RobotModel::StationBiasAcceleration(RobotWorkspace& ws_h,
                                                    const Eigen::Ref<const Eigen::VectorXd>& q,
                                                    const Eigen::Ref<const Eigen::VectorXd>& v,
                                                    const Station& s) const {
  Ws& ws = Check("StationBiasAcceleration", ws_h.impl_.get(), impl_.get());
  CheckVector("StationBiasAcceleration", "q", q, *impl_);
  CheckVector("StationBiasAcceleration", "v", v, *impl_);
  CheckStation("StationBiasAcceleration", s, *impl_);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  return StationBias(ws, s);
}

void RobotModel::MassMatrix(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                            Eigen::Ref<Eigen::MatrixXd> mass_matrix) const {
  Ws& ws = Check("MassMatrix", ws_h.impl_.get(), impl_.get());
  CheckVector("MassMatrix", "q", q, *impl_);
  CheckOutput("MassMatrix", "mass_matrix", mass_matrix.rows(), mass_matrix.cols(), impl_->n(),
              impl_->n());
  SetPositions(ws, q);
  ComputeMassMatrix(ws, mass_matrix);
}

void RobotModel::Coriolis(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                          const Eigen::Ref<const Eigen::VectorXd>& v,
                          Eigen::Ref<Eigen::VectorXd> b) const {
  Ws& ws = Check("Coriolis", ws_h.impl_.get(), impl_.get());
  CheckVector("Coriolis", "q", q, *impl_);
  CheckVector("Coriolis", "v", v, *impl_);
  CheckOutput("Coriolis", "b", b.rows(), 1, impl_->n(), 1);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  ComputeBiasAndGravity(ws, nullptr, nullptr, &b, nullptr);
}

void RobotModel::Gravity(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                         Eigen::Ref<Eigen::VectorXd> g) const {
  Ws& ws = Check("Gravity", ws_h.impl_.get(), impl_.get());
  CheckVector("Gravity", "q", q, *impl_);
  CheckOutput("Gravity", "g", g.rows(), 1, impl_->n(), 1);
  SetPositions(ws, q);
  ComputeBiasAndGravity(ws, nullptr, nullptr, nullptr, &g);
}

double RobotModel::PotentialEnergy(RobotWorkspace& ws_h,
                                   const Eigen::Ref<const Eigen::VectorXd>& q) const {
  Ws& ws = Check("PotentialEnergy", ws_h.impl_.get(), impl_.get());
  CheckVector("PotentialEnergy", "q", q, *impl_);
  SetPositions(ws, q);
  double e = 0.0;
  for (int i = 1; i < impl_->nb(); ++i)
    e -= impl_->bodies[i].mass * impl_->gravity.dot(ws.com.col(i));
  return e;
}

double RobotModel::KineticEnergy(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v) const {
  Ws& ws = Check("KineticEnergy", ws_h.impl_.get(), impl_.get());
  CheckVector("KineticEnergy", "q", q, *impl_);
  CheckVector("KineticEnergy", "v", v, *impl_);
  SetPositions(ws, q);
  ComputeMassMatrix(ws, ws.mass);
  ws.rhs.noalias() = ws.mass * v;  // into the workspace: `v.dot(ws.mass * v)` would malloc
  return 0.5 * v.dot(ws.rhs);
}

void RobotModel::ComputeDynamics(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v, const Station& s,
                                 RobotDynamics& out) const {
  Ws& ws = Check("ComputeDynamics", ws_h.impl_.get(), impl_.get());
  const int n = impl_->n();
  CheckVector("ComputeDynamics", "q", q, *impl_);
  CheckVector("ComputeDynamics", "v", v, *impl_);
  CheckStation("ComputeDynamics", s, *impl_);
  CheckOutput("ComputeDynamics", "out.mass_matrix", out.mass_matrix.rows(), out.mass_matrix.cols(),
              n, n);
  CheckOutput("ComputeDynamics", "out.coriolis", out.coriolis.size(), 1, n, 1);
  CheckOutput("ComputeDynamics", "out.gravity", out.gravity.size(), 1, n, 1);
  CheckOutput("ComputeDynamics", "out.tool_jacobian", 3, out.tool_jacobian.cols(), 3, n);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  ComputeMassMatrix(ws, out.mass_matrix);                                    // A(q), eq. (12)
  ComputeBiasAndGravity(ws, &out.coriolis, &out.gravity, nullptr, nullptr);  // b, g, eq. (12)
  out.tool_position = StationWorld(ws, s);
  out.tool_velocity = StationVel(ws, s);
  FillJacobian(ws, s, false, out.tool_jacobian);
  out.tool_bias_acceleration = StationBias(ws, s);
}

void RobotModel::ComputeDynamics(RobotWorkspace& ws, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 RobotDynamics& out) const {
  ComputeDynamics(ws, q, v, impl_->tool, out);
}

void RobotModel::ForwardDynamics(RobotWorkspace& ws_h, const Eigen::Ref<const Eigen::VectorXd>& q,
                                 const Eigen::Ref<const Eigen::VectorXd>& v,
                                 const Eigen::Ref<const Eigen::VectorXd>& tau,
                                 const Vector6d& tool_wrench,
                                 Eigen::Ref<Eigen::VectorXd> qdd) const {
  Ws& ws = Check("ForwardDynamics", ws_h.impl_.get(), impl_.get());
  const Model& m = *impl_;
  CheckVector("ForwardDynamics", "q", q, m);
  CheckVector("ForwardDynamics", "v", v, m);
  CheckVector("ForwardDynamics", "tau", tau, m);
  if (!tool_wrench.allFinite()) Fail("ForwardDynamics", "tool_wrench is not finite");
  CheckOutput("ForwardDynamics", "qdd", qdd.rows(), 1, m.n(), 1);
  SetPositions(ws, q);
  SetVelocities(ws, v);
  ComputeMassMatrix(ws, ws.mass);
  ComputeBiasAndGravity(ws, &ws.bias, &ws.grav, nullptr, nullptr);
  // τ + J_toolᵀ w − b − g − D q̇, eq. (12)
  ws.rhs = tau - ws.bias - ws.grav - m.damping.cwiseProduct(v);
  const Station& s = m.tool;
  const Vector3d p = StationWorld(ws, s);
  const Vector3d torque = tool_wrench.head<3>(), force = tool_wrench.tail<3>();
  for (int k : m.bodies[s.link].dofs) {
    const int i = m.dof_body[k];
    const Vector3d a = ws.axis.col(i);
    ws.rhs[k] += m.bodies[i].prismatic ? a.dot(force)
                                       : a.dot(torque) + a.cross(p - ws.origin.col(i)).dot(force);
  }
  ws.llt.compute(ws.mass);
  if (ws.llt.info() != Eigen::Success)
    throw std::runtime_error("RobotModel::ForwardDynamics: mass matrix of '" + m.name +
                             "' is not positive definite at this q");
  qdd = ws.rhs;
  ws.llt.solveInPlace(qdd);
}

// ---------------------------------------------------------------------------------------------
namespace internal {

const UrdfSpec& RobotModelAccess::Spec(const RobotModel& model) { return model.impl_->spec; }

}  // namespace internal
}  // namespace dac::multibody
