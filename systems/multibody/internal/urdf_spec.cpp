#include "dac/systems/multibody/internal/urdf_spec.h"

#include <console_bridge/console.h>

#include <urdf_parser/urdf_parser.h>
#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <iomanip>
#include <mutex>
#include <regex>
#include <sstream>

namespace dac::multibody::internal {
namespace {

// Collects urdfdom's messages (it reports through console_bridge and returns only null).
class CaptureHandler final : public console_bridge::OutputHandler {
 public:
  void log(const std::string& text, console_bridge::LogLevel level, const char* /*filename*/,
           int /*line*/) override {
    if (level >= console_bridge::CONSOLE_BRIDGE_LOG_WARN) messages.push_back(text);
  }
  std::vector<std::string> messages;
};

std::mutex& ConsoleMutex() {
  static std::mutex m;
  return m;
}

std::string RegexEscape(const std::string& s) {
  static const std::regex special{R"([.^$|()\[\]{}*+?\\])"};
  return std::regex_replace(s, special, R"(\$&)");
}

// 1-based line of the element <tag ... name="name">, or 0 if not found.
int LineOf(const std::string& xml, const std::string& tag, const std::string& name) {
  const std::regex re{"<" + tag + R"(\b[^>]*\bname\s*=\s*["'])" + RegexEscape(name) + "[\"']"};
  std::smatch m;
  if (!std::regex_search(xml, m, re)) return 0;
  return 1 + static_cast<int>(std::count(xml.begin(), xml.begin() + m.position(0), '\n'));
}

std::string Where(const std::string& source, int line) {
  return line > 0 ? source + ":" + std::to_string(line) : source;
}

[[noreturn]] void FailAt(const std::string& xml, const std::string& source, const std::string& tag,
                         const std::string& name, const std::string& what) {
  throw UrdfError(Where(source, LineOf(xml, tag, name)) + ": " + tag + " '" + name + "': " + what);
}

std::string Fmt(double x) {
  std::ostringstream os;
  os << std::setprecision(6) << x;
  return os.str();
}

Eigen::Isometry3d ToIsometry(const urdf::Pose& p) {
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond quat(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z);
  x.linear() = quat.normalized().toRotationMatrix();
  x.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  return x;
}

const char* TypeName(int type) {
  switch (type) {
    case urdf::Joint::REVOLUTE:
      return "revolute";
    case urdf::Joint::CONTINUOUS:
      return "continuous";
    case urdf::Joint::PRISMATIC:
      return "prismatic";
    case urdf::Joint::FLOATING:
      return "floating";
    case urdf::Joint::PLANAR:
      return "planar";
    case urdf::Joint::FIXED:
      return "fixed";
    default:
      return "unknown";
  }
}

}  // namespace

std::string CheckMassProperties(double mass, const Eigen::Matrix3d& inertia) {
  if (!std::isfinite(mass) || mass <= 0.0) return "non-positive mass " + Fmt(mass) + " kg";
  if (!inertia.allFinite()) return "inertia has a non-finite entry";
  if ((inertia - inertia.transpose()).cwiseAbs().maxCoeff() > 1e-12 * inertia.cwiseAbs().maxCoeff())
    return "inertia is not symmetric";
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d p = eig.eigenvalues();  // ascending
  const std::string moments = Fmt(p[0]) + ", " + Fmt(p[1]) + ", " + Fmt(p[2]);
  // Positive semi-definite: a zero moment means all the mass lies on that principal axis (a thin
  // rod along it; a point mass has all three zero). The eigen solver's rounding may make such a
  // moment slightly negative.
  const double zero = 1e-12 * p.cwiseAbs().maxCoeff();
  if (p[0] < -zero)
    return "inertia is not physically valid (negative principal moment: principal moments " +
           moments + ")";
  // The largest moment may not exceed the sum of the other two (equality: a planar body, a rod).
  if (p[0] + p[1] < p[2] * (1.0 - 1e-9) - zero)
    return "inertia is not physically valid (principal moments " + moments +
           " break the triangle inequality)";
  return {};
}

namespace {

// urdfdom's parse of xml, with the messages it logged (console_bridge's output captured).
urdf::ModelInterfaceSharedPtr ParseCapturing(const std::string& xml,
                                             std::vector<std::string>* messages) {
  urdf::ModelInterfaceSharedPtr model;
  std::lock_guard<std::mutex> lock(ConsoleMutex());
  CaptureHandler handler;
  console_bridge::useOutputHandler(&handler);
  try {
    model = urdf::parseURDF(xml);
  } catch (const std::exception& e) {
    handler.messages.push_back(e.what());
    model.reset();
  }
  console_bridge::restorePreviousOutputHandler();
  *messages = std::move(handler.messages);
  return model;
}

// The refusal of a document urdfdom rejected: its messages, at the first element they name.
[[noreturn]] void ThrowRejected(const std::string& xml, const std::string& source,
                                const std::vector<std::string>& messages) {
  std::string text;
  int line = 0;
  // urdfdom names elements as "joint [name]" / "link [name]": find the first one in the text.
  static const std::regex named{R"((joint|link) \[([^\]]+)\])", std::regex::icase};
  for (const auto& m : messages) {
    text += (text.empty() ? "" : "; ") + m;
    for (auto it = std::sregex_iterator(m.begin(), m.end(), named);
         line == 0 && it != std::sregex_iterator(); ++it) {
      std::string tag = (*it)[1];
      std::transform(tag.begin(), tag.end(), tag.begin(), ::tolower);
      line = LineOf(xml, tag, (*it)[2]);
    }
  }
  if (text.empty()) text = "not a valid URDF document";
  throw UrdfError(Where(source, line) + ": URDF rejected: " + text);
}

// A link: its name, parent joint and mass properties (the inertia about the com, in the link's
// frame), checked.
LinkSpec ReadLink(const std::string& xml, const std::string& source, const urdf::Link& l,
                  int parent_joint) {
  LinkSpec ls;
  ls.name = l.name;
  ls.parent_joint = parent_joint;
  if (l.inertial) {
    const urdf::Inertial& in = *l.inertial;
    const Eigen::Isometry3d x = ToIsometry(in.origin);
    Eigen::Matrix3d i_c;
    i_c << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
    ls.has_mass = true;
    ls.mass = in.mass;
    ls.com = x.translation();
    ls.inertia = x.linear() * i_c * x.linear().transpose();
    const std::string fault = CheckMassProperties(in.mass, i_c);
    if (!fault.empty()) FailAt(xml, source, "link", l.name, fault);
  }
  return ls;
}

// The joint's kind and type: revolute, continuous and prismatic move, fixed does not.
void ReadJointType(const std::string& xml, const std::string& source, const urdf::Joint& j,
                   JointSpec* js) {
  switch (j.type) {
    case urdf::Joint::REVOLUTE:
      js->kind = JointKind::kMovable;
      js->info.type = JointType::kRevolute;
      break;
    case urdf::Joint::CONTINUOUS:
      js->kind = JointKind::kMovable;
      js->info.type = JointType::kContinuous;
      break;
    case urdf::Joint::PRISMATIC:
      js->kind = JointKind::kMovable;
      js->info.type = JointType::kPrismatic;
      break;
    case urdf::Joint::FIXED:
      js->kind = JointKind::kFixed;
      break;
    default:
      FailAt(xml, source, "joint", j.name,
             std::string("joint type '") + TypeName(j.type) +
                 "' is not supported (supported: revolute, continuous, prismatic, fixed)");
  }
}

// A movable joint's axis, limits and damping, checked.
void ReadJointMotion(const std::string& xml, const std::string& source, const urdf::Joint& j,
                     JointSpec* js) {
  const Eigen::Vector3d axis(j.axis.x, j.axis.y, j.axis.z);
  if (!axis.allFinite() || axis.norm() < 1e-12)
    FailAt(xml, source, "joint", j.name, "axis has zero length");
  js->info.axis = axis.normalized();
  if (j.limits) {
    if (js->info.type != JointType::kContinuous) {
      js->info.lower = j.limits->lower;
      js->info.upper = j.limits->upper;
      if (!(js->info.lower <= js->info.upper))
        FailAt(
            xml, source, "joint", j.name,
            "lower limit " + Fmt(js->info.lower) + " exceeds upper limit " + Fmt(js->info.upper));
    }
    if (j.limits->velocity > 0.0) js->info.velocity_limit = j.limits->velocity;
    if (j.limits->effort > 0.0) js->info.effort_limit = j.limits->effort;
  }
  if (j.dynamics) {
    if (!std::isfinite(j.dynamics->damping) || j.dynamics->damping < 0.0)
      FailAt(xml, source, "joint", j.name, "negative damping " + Fmt(j.dynamics->damping));
    js->info.damping = j.dynamics->damping;
  }
}

// A joint below link `parent_link`: its names, origin, type and (movable) motion, checked.
JointSpec ReadJoint(const std::string& xml, const std::string& source, const urdf::Joint& j,
                    int parent_link) {
  JointSpec js;
  js.info.name = j.name;
  js.info.parent_link = j.parent_link_name;
  js.info.child_link = j.child_link_name;
  js.parent_link = parent_link;
  js.origin = ToIsometry(j.parent_to_joint_origin_transform);
  ReadJointType(xml, source, j, &js);
  if (j.mimic) FailAt(xml, source, "joint", j.name, "mimic joints are not supported");
  if (js.kind == JointKind::kMovable) ReadJointMotion(xml, source, j, &js);
  return js;
}

// A movable joint must move some mass, or A(q) is singular.
void CheckJointsMoveMass(const std::string& xml, const std::string& source, const UrdfSpec& spec) {
  std::vector<bool> subtree_has_mass(spec.links.size(), false);
  for (int i = static_cast<int>(spec.links.size()) - 1; i >= 0; --i) {
    const LinkSpec& l = spec.links[i];
    if (l.has_mass) subtree_has_mass[i] = true;
    if (l.parent_joint >= 0 && subtree_has_mass[i])
      subtree_has_mass[spec.joints[l.parent_joint].parent_link] = true;
  }
  for (const JointSpec& j : spec.joints) {
    if (j.kind == JointKind::kMovable && !subtree_has_mass[j.child_link])
      FailAt(xml, source, "joint", j.info.name,
             "moves no link with mass (child link '" + j.info.child_link +
                 "' and its descendants have no <inertial>), so the mass matrix would be "
                 "singular");
  }
}

}  // namespace

UrdfSpec ParseUrdf(const std::string& xml, const std::string& source) {
  std::vector<std::string> messages;
  const urdf::ModelInterfaceSharedPtr model = ParseCapturing(xml, &messages);
  if (!model) ThrowRejected(xml, source, messages);
  if (!model->getRoot()) throw UrdfError(source + ": URDF has no root link");

  UrdfSpec spec;
  spec.name = model->getName();

  // Depth-first from the root.
  struct Item {
    urdf::LinkConstSharedPtr link;
    int parent_joint;
  };
  std::vector<Item> stack{{model->getRoot(), -1}};
  while (!stack.empty()) {
    Item it = stack.back();
    stack.pop_back();
    const urdf::Link& l = *it.link;
    const int link_index = static_cast<int>(spec.links.size());
    spec.links.push_back(ReadLink(xml, source, l, it.parent_joint));
    if (it.parent_joint >= 0) spec.joints[it.parent_joint].child_link = link_index;

    // Push children in reverse so that the first child is visited first.
    for (auto jt = l.child_joints.rbegin(); jt != l.child_joints.rend(); ++jt) {
      const urdf::Joint& j = **jt;
      const int joint_index = static_cast<int>(spec.joints.size());
      spec.joints.push_back(ReadJoint(xml, source, j, link_index));
      stack.push_back({model->getLink(j.child_link_name), joint_index});
      if (!stack.back().link)
        FailAt(xml, source, "joint", j.name, "child link '" + j.child_link_name + "' not found");
    }
  }
  CheckJointsMoveMass(xml, source, spec);
  return spec;
}

}  // namespace dac::multibody::internal
