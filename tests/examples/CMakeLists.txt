# Tests of the experiment examples: their shared pieces (config files, run log, summary) and,
# once the examples are built, short runs of each checked from the CSV they write, and their
# refusal of bad configs.
dac_add_test(test_config_io SOURCES config_io_test.cpp LIBS dac_experiment_io)
dac_add_test(test_run_log SOURCES run_log_test.cpp LIBS dac_experiment_io)
dac_add_test(test_run_summary SOURCES run_summary_test.cpp LIBS dac_experiment_io)
dac_add_test(test_run_recorder SOURCES run_recorder_test.cpp LIBS dac_experiment_common)

# Whole runs of the example executables (they must be built first).
dac_add_test(test_experiments SOURCES experiments_test.cpp LIBS dac_experiment_io)
dac_add_test(test_bad_config SOURCES bad_config_test.cpp LIBS dac_experiment_io)
foreach(_t test_experiments test_bad_config)
  add_dependencies(${_t} dac_planar_known dac_planar_unknown dac_lwr_phantom)
endforeach()

# dac_lwr_deploy against dac_krc_emulator and dac_marker_sender, real processes on loopback UDP,
# and the same scenario simulated.
dac_add_test(test_lwr_deploy SOURCES lwr_deploy_test.cpp
             LIBS dac::analysis dac::diagrams dac::realtime dac_experiment_io LABELS hil SERIAL)
add_dependencies(test_lwr_deploy dac_lwr_deploy dac_krc_emulator dac_marker_sender)

# The README's C++ example, compiled and run: its ```cpp block after <!-- readme-example -->,
# extracted at build time (edit the README, and the test compiles the edit).
set(_readme_dir ${CMAKE_CURRENT_BINARY_DIR}/readme_example)
set(_readme_parts ${_readme_dir}/readme_example_includes.inc
                  ${_readme_dir}/readme_example_body.inc)
file(MAKE_DIRECTORY ${_readme_dir})
add_custom_command(
  OUTPUT ${_readme_parts}
  COMMAND ${CMAKE_COMMAND} -DREADME=${PROJECT_SOURCE_DIR}/README.md -DOUTPUT_DIR=${_readme_dir}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/extract_readme_example.cmake
  DEPENDS ${PROJECT_SOURCE_DIR}/README.md ${CMAKE_CURRENT_SOURCE_DIR}/extract_readme_example.cmake
  COMMENT "Extracting the README's C++ example"
  VERBATIM)
dac_add_test(test_readme_example SOURCES readme_example_test.cpp ${_readme_parts}
             LIBS dac::analysis dac::primitives dac::constraint_blocks dac::control dac::multibody)
target_include_directories(test_readme_example PRIVATE ${_readme_dir})

# The LWR phantom's plant section (model mismatch, friction, noise, jitter) and PlantRobotChoice:
# the diagrams it builds and short runs of the first engage.
if(TARGET dac_simbody)
  dac_add_test(test_plant_choice SOURCES plant_choice_test.cpp LIBS dac_experiment_common)
endif()

# dac_campaign (examples/campaign).
add_subdirectory(campaign)

# The browser viewer of the examples (--viewer, DIR/<name>.html) in headless Chromium: only
# with chromium found (tests/systems/visualization/viewer_server_tests.cmake warns otherwise).
find_program(DAC_CHROMIUM NAMES chromium chromium-browser)
if(TARGET dac_viewer_server AND DAC_CHROMIUM)
  dac_add_test(test_example_viewer SOURCES viewer_test.cpp
               LIBS dac_experiment_io dac::viewer_server LABELS browser TIMEOUT 180 SERIAL)
  target_compile_definitions(test_example_viewer PRIVATE DAC_CHROMIUM="${DAC_CHROMIUM}")
  add_dependencies(test_example_viewer dac_lwr_phantom dac_lwr_deploy dac_krc_emulator
                   dac_marker_sender)
endif()
