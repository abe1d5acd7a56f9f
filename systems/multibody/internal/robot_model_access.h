#pragma once
/// RobotModelAccess — what other dac libraries need of a RobotModel beyond its public interface:
/// the parsed URDF it was built from, from which dac::simbody builds its Simbody tree (same links,
/// joints, frames and mass properties; link i of the spec is link i of the model).

#include "dac/systems/multibody/internal/urdf_spec.h"
#include "dac/systems/multibody/robot_model.h"

namespace dac::multibody::internal {

struct RobotModelAccess {
  static const UrdfSpec& Spec(const RobotModel& model);
};

}  // namespace dac::multibody::internal
