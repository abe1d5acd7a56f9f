# dac::experiments — the paper's experiments as runs: the scenario configs read from and written
# to JSON/YAML (config_io, experiment_configs), the run itself (experiment_runner: the recorder
# block, the Simulator, the snapshots), its log and summary, the plant choice, the browser
# viewer of a run (with DAC_WITH_VIEWER), and the files a run writes (the diagram's picture, the plots).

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
set(DAC_PYTHON_EXECUTABLE ${DAC_PYTHON_EXECUTABLE} CACHE INTERNAL "The plots' Python")

find_package(nlohmann_json REQUIRED)
find_package(yaml-cpp REQUIRED)
# The viewer of a run (viewer_attachment: the replay page, --viewer) only when the build has
# the viewer (DAC_WITH_VIEWER); without it a run writes no page and --viewer is refused.
set(_viewer_sources "")
set(_viewer_deps "")
if(TARGET dac_viewer_server)
  set(_viewer_sources viewer_attachment.cpp)
  set(_viewer_deps dac::visualization dac::viewer_server)
endif()
dac_add_library(experiments
  SOURCES config_io.cpp run_log.cpp run_summary.cpp output_files.cpp run_recorder.cpp
          experiment_configs.cpp experiment_runner.cpp experiment_runs.cpp
          ${_viewer_sources} ${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.cpp
  DEPS Eigen3::Eigen nlohmann_json::nlohmann_json dac::diagrams dac::analysis
       dac::replay_codec dac::constraint_blocks ${_viewer_deps}
  PRIVATE_DEPS yaml-cpp)
target_compile_definitions(dac_experiments PRIVATE
  DAC_PYTHON_EXECUTABLE="${DAC_PYTHON_EXECUTABLE}"
  DAC_EXPERIMENTS_WITH_VIEWER=$<IF:$<TARGET_EXISTS:dac_viewer_server>,1,0>)
# The plotting scripts (plots/), embedded: output_files.h.
set(_plots ${CMAKE_CURRENT_SOURCE_DIR}/plots)
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/plot_scripts.cpp
          -DNAMESPACE=dac::experiments -DFUNCTION=EmbeddedPlotScripts
          -DHEADER=dac/diagrams/experiments/output_files.h
          "-DINPUTS=plot_log.py=${_plots}/plot_log.py|plot_experiment.py=${_plots}/plot_experiment.py|plot_campaign.py=${_plots}/plot_campaign.py"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${_plots}/plot_log.py ${_plots}/plot_experiment.py ${_plots}/plot_campaign.py
          ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the plotting scripts (plots/)"
  VERBATIM)
