# dac_diagrams — the paper's experiments as diagrams (one builder per scenario family; the
# planar pair share planar_scenario.cpp). Wiring only: every computation lives in the blocks of
# systems/.
dac_add_library(diagrams
  SOURCES
    robot_choice.cpp
    experiment_diagram.cpp
    plant_effects.cpp
    planar_scenario.cpp
    planar_unknown_motion.cpp
    planar_known_motion.cpp
    surface_compensation.cpp
    lwr_phantom.cpp
    lwr_phantom_deploy.cpp
  DEPS dac::framework dac::primitives dac::multibody dac::constraints dac::constraint_blocks
       dac::control dac::hardware dac::visualization)
target_compile_definitions(dac_diagrams PRIVATE
  DAC_DIAGRAMS_MODELS_DIR="${PROJECT_SOURCE_DIR}/systems/multibody/models"
  DAC_DIAGRAMS_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
