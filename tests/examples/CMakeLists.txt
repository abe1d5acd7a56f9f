# Tests of the example programs: short runs of each checked from the CSV they write, and their
# refusal of bad configs (the library they call: tests/diagrams/experiments).

# Whole runs of the example executables (they must be built first).
dac_add_test(test_experiments SOURCES experiments_test.cpp LIBS dac::experiments)
dac_add_test(test_bad_config SOURCES bad_config_test.cpp LIBS dac::experiments)
foreach(_t test_experiments test_bad_config)
  add_dependencies(${_t} dac_planar_known dac_planar_unknown dac_lwr_phantom)
endforeach()

# dac_lwr_deploy against dac_krc_emulator and dac_marker_sender, real processes on loopback UDP,
# and the same scenario simulated.
dac_add_test(test_lwr_deploy SOURCES lwr_deploy_test.cpp
             LIBS dac::analysis dac::diagrams dac::realtime dac::experiments LABELS hil SERIAL)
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

# dac_campaign (examples/campaign): whole campaigns, in process and as processes.
add_subdirectory(campaign)

# The browser viewer of the examples (--viewer, DIR/<name>.html) in headless Chromium: only
# with chromium found (tests/systems/visualization/viewer_server_tests.cmake warns otherwise).
find_program(DAC_CHROMIUM NAMES chromium chromium-browser)
if(TARGET dac_viewer_server AND DAC_CHROMIUM)
  dac_add_test(test_example_viewer SOURCES viewer_test.cpp
               LIBS dac::experiments LABELS browser TIMEOUT 180 SERIAL)
  target_compile_definitions(test_example_viewer PRIVATE DAC_CHROMIUM="${DAC_CHROMIUM}")
  add_dependencies(test_example_viewer dac_lwr_phantom dac_lwr_deploy dac_krc_emulator
                   dac_marker_sender)
endif()
add_subdirectory(python)
