# The Python the plots run with: the first of these that can import matplotlib (a python3 on PATH,
# e.g. a pyenv shim, may not have it). $DAC_PYTHON overrides it at run time.
set(DAC_PYTHON_EXECUTABLE "python3")
foreach(_candidate /usr/bin/python3 python3)
  execute_process(COMMAND ${_candidate} -c "import matplotlib, numpy"
                  RESULT_VARIABLE _rc OUTPUT_QUIET ERROR_QUIET)
  if(_rc EQUAL 0)
    set(DAC_PYTHON_EXECUTABLE ${_candidate})
    break()
  endif()
endforeach()

add_library(dac_example_common STATIC output_files.cpp)
target_link_libraries(dac_example_common PUBLIC dac::framework)
target_include_directories(dac_example_common PUBLIC ${DAC_EXAMPLES_INCLUDE_DIR})
target_compile_definitions(dac_example_common PRIVATE
  DAC_PLOT_SCRIPTS_DIR="${PROJECT_SOURCE_DIR}/examples/plots"
  DAC_PYTHON_EXECUTABLE="${DAC_PYTHON_EXECUTABLE}")
dac_set_warnings(dac_example_common)

# What the experiment examples share (dac_planar_unknown, dac_planar_known, dac_lwr_phantom).
# dac_experiment_io: config files, the run log, the summary and the CLI (no diagrams);
# dac_experiment_common: the recorder block, the scenario configs and the run itself.
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
add_library(dac_experiment_io STATIC config_io.cpp run_log.cpp run_summary.cpp cli.cpp)
target_link_libraries(dac_experiment_io
  PUBLIC Eigen3::Eigen CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE yaml-cpp)
target_include_directories(dac_experiment_io PUBLIC ${DAC_EXAMPLES_INCLUDE_DIR})
dac_set_warnings(dac_experiment_io)

add_library(dac_experiment_common STATIC run_recorder.cpp experiment_configs.cpp
                                         experiment_runner.cpp experiment_runs.cpp plant_choice.cpp)
target_link_libraries(dac_experiment_common
  PUBLIC dac_experiment_io dac_example_common dac::diagrams dac::analysis)
# plant.dynamics = "simbody" (plant_choice.cpp): SimbodyPlant's header has no Simbody type, so
# linking dac::simbody is enough (no C++17 / NDEBUG settings here).
if(TARGET dac_simbody)
  target_link_libraries(dac_experiment_common PUBLIC dac::simbody)
  target_compile_definitions(dac_experiment_common PRIVATE DAC_EXAMPLES_WITH_SIMBODY=1)
endif()
dac_set_warnings(dac_experiment_common)

# The browser viewer of an experiment run (--viewer, DIR/<name>.html): viewer_attachment.h.
add_library(dac_viewer_attachment STATIC viewer_attachment.cpp)
target_link_libraries(dac_viewer_attachment
  PUBLIC dac_experiment_io dac::visualization dac::viewer_server dac::constraint_blocks)
dac_set_warnings(dac_viewer_attachment)
target_link_libraries(dac_experiment_common PUBLIC dac_viewer_attachment)
