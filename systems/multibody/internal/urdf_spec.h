#pragma once
/// UrdfSpec — a URDF read with urdfdom and checked, as plain data (no Simbody): links in
/// depth-first order from the root with their mass properties, joints with their frames.
/// RobotModel builds its body table from this, and dac::simbody its Simbody tree. Every fault
/// throws UrdfError naming the source, the line of the element where it can be found, and the
/// link or joint.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "dac/systems/multibody/robot_model.h"

namespace dac::multibody::internal {

struct LinkSpec {
  std::string name;
  int parent_joint = -1;  ///< index into UrdfSpec::joints; -1 for the root
  bool has_mass = false;  ///< false: the link has no <inertial> (massless frame)
  double mass = 0.0;      ///< kg
  Eigen::Vector3d com = Eigen::Vector3d::Zero();      ///< centre of mass, link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< about the CoM, link-frame axes
};

enum class JointKind { kMovable, kFixed };

struct JointSpec {
  JointKind kind = JointKind::kFixed;
  JointInfo info;        ///< name, type, links, axis (unit), limits, damping
  int parent_link = -1;  ///< indices into UrdfSpec::links
  int child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  ///< child frame in parent frame at q=0
};

struct UrdfSpec {
  std::string name;               ///< <robot name>
  std::vector<LinkSpec> links;    ///< depth-first from the root (links[0])
  std::vector<JointSpec> joints;  ///< in discovery order; reach them through links[i].parent_joint
};

/// Parses and checks URDF text. `source` names it in messages (a file name or "<string>").
UrdfSpec ParseUrdf(const std::string& urdf_xml, const std::string& source);

/// Checks a mass and rotational inertia (about the CoM), as a rigid body's: mass > 0 and finite,
/// inertia finite and symmetric, principal moments ≥ 0 (positive semi-definite) and satisfying the
/// triangle inequality (each at most the sum of the other two). Degenerate bodies are valid: a
/// zero inertia is a point mass, one zero moment a thin rod (I = (a, a, 0)). Returns an empty
/// string if valid, else the reason (with the moments), e.g. "principal moments 0.01, 0.01, 0.03
/// break the triangle inequality". Moments within 1e-12 of the largest count as zero.
std::string CheckMassProperties(double mass, const Eigen::Matrix3d& inertia);

}  // namespace dac::multibody::internal
