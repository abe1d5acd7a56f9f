#pragma once
/// PlantRobotChoice — the robot block a scenario's plant section asks for (diagrams/
/// plant_effects.h): plant.dynamics = "nominal" is the MultibodyPlant, "simbody" dac::simbody's
/// SimbodyPlant (Simbody's own forward dynamics). The scenario builder hands the choice the
/// plant's model — the nominal one, or the URDF with perturbed inertials when plant.mass_percent,
/// com_offset_m or inertia_percent is set — so the four combinations (MultibodyPlant or
/// SimbodyPlant, nominal or perturbed) come from this one choice and the builder.
///
/// The SimbodyPlant's "dynamics" output is the handed model's recursions at Simbody's state
/// (SimbodyPlantOptions::dynamics_model): the controller's numbers come from RobotModel in every
/// case, only the integrated physics is Simbody's. For a perturbed plant the controller reads the
/// nominal model anyway ("controller_model").
///
/// Built without Simbody (DAC_WITH_SIMBODY=OFF), "simbody" throws std::invalid_argument.

#include "dac/diagrams/plant_effects.h"
#include "dac/diagrams/robot_choice.h"

namespace dac::experiments {

diagrams::RobotChoice PlantRobotChoice(const diagrams::PlantConfig& plant);

}  // namespace dac::experiments
