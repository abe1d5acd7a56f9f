#include "dac/diagrams/experiments/plant_choice.h"

#include <stdexcept>
#include <utility>

#if DAC_EXPERIMENTS_WITH_SIMBODY
#include "dac/diagrams/simbody_robot_choice.h"
#endif

namespace dac::experiments {

diagrams::RobotChoice PlantRobotChoice(const diagrams::PlantConfig& plant) {
  if (plant.dynamics == "nominal") return diagrams::RobotChoice::SimulatedPlant();
  if (plant.dynamics != "simbody") {
    throw std::invalid_argument("'plant.dynamics' = '" + plant.dynamics +
                                "' must be one of 'nominal', 'simbody'");
  }
#if DAC_EXPERIMENTS_WITH_SIMBODY
  diagrams::RobotChoice choice = diagrams::SimbodyRobot();
  choice.make = [](const multibody::RobotModel& model, const Eigen::VectorXd& initial_positions) {
    simbody::SimbodyPlantOptions options;
    options.dynamics_model = model;
    return diagrams::SimbodyRobot(std::move(options)).make(model, initial_positions);
  };
  return choice;
#else
  throw std::invalid_argument(
      "'plant.dynamics' = 'simbody' needs dac::simbody, which this build does not have "
      "(DAC_WITH_SIMBODY=OFF)");
#endif
}

}  // namespace dac::experiments
