#pragma once
/// SimbodyRobot — the RobotChoice that puts dac::simbody's SimbodyPlant in place of the robot of
/// a scenario: the controller then runs against Simbody's forward dynamics of the same URDF (or,
/// with options.dynamics_model, against the physics of another model). Needs dac::simbody in the
/// link line besides dac::diagrams.

#include <memory>
#include <utility>

#include <Eigen/Core>

#include "dac/diagrams/robot_choice.h"
#include "dac/systems/multibody/robot_model.h"
#include "dac/systems/multibody/simbody/simbody_plant.h"

namespace dac::diagrams {

/// The Simbody plant starting at rest at the scenario's initial positions, built from the model
/// the scenario loaded. `options.initial_positions` is overwritten by the scenario's.
inline RobotChoice SimbodyRobot(simbody::SimbodyPlantOptions options = {}) {
  RobotChoice choice;
  choice.description = "Simbody plant (SimbodyPlant)";
  choice.make = [options = std::move(options)](const multibody::RobotModel& model,
                                               const Eigen::VectorXd& initial_positions) {
    simbody::SimbodyPlantOptions o = options;
    o.initial_positions = initial_positions;
    return std::make_unique<simbody::SimbodyPlant>(model, o);
  };
  return choice;
}

}  // namespace dac::diagrams
