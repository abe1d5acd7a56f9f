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
    package_data.cpp
    ${CMAKE_CURRENT_BINARY_DIR}/package_data_files.cpp
  DEPS dac::framework dac::primitives dac::multibody dac::constraints dac::constraint_blocks
       dac::control dac::hardware)
# RobotChoice::SimbodyPlant: with dac::simbody (DAC_WITH_SIMBODY; SimbodyPlant's header has no
# Simbody type, so the link is enough).
if(TARGET dac_simbody)
  target_link_libraries(dac_diagrams PUBLIC dac::simbody)
  target_compile_definitions(dac_diagrams PRIVATE DAC_DIAGRAMS_WITH_SIMBODY=1)
else()
  target_compile_definitions(dac_diagrams PRIVATE DAC_DIAGRAMS_WITH_SIMBODY=0)
endif()

# The package's data files, embedded (package_data.h): package://dac/<key>.
set(_package_files models/lwr4plus.urdf=${PROJECT_SOURCE_DIR}/systems/multibody/models/lwr4plus.urdf
                   models/planar2.urdf=${PROJECT_SOURCE_DIR}/systems/multibody/models/planar2.urdf
                   models/planar3.urdf=${PROJECT_SOURCE_DIR}/systems/multibody/models/planar3.urdf
                   data/wave_template.xyz=${CMAKE_CURRENT_SOURCE_DIR}/data/wave_template.xyz)
set(_package_paths ${_package_files})
list(TRANSFORM _package_paths REPLACE "^[^=]*=" "")
list(JOIN _package_files "|" _package_inputs)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/package_data_files.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/package_data_files.cpp
          -DNAMESPACE=dac::diagrams -DFUNCTION=EmbeddedPackageFiles
          -DHEADER=dac/diagrams/package_data.h "-DINPUTS=${_package_inputs}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_package_paths} ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the package's data files (package_data.h)"
  VERBATIM)

# The experiments as runs (dac::experiments) and the studies over them (dac::campaigns).
add_subdirectory(experiments)
add_subdirectory(campaign)
# The Python module dac (pybind11), when DAC_WITH_PYTHON and pybind11 is found.
if(DAC_WITH_PYTHON)
  add_subdirectory(python)
endif()
