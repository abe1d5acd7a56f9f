# The Python module `dac` (pybind11): the framework, the Simulator, the blocks, the scenarios and
# the campaign from Python (README.md, "Python"). One source per bound area; module.cpp makes the
# extension dac._dac, and the package (dac/__init__.py) re-exports it. Built into
# <build>/python/dac so that PYTHONPATH=<build>/python python3 -c "import dac" works, installed
# under <prefix>/lib/python3/dist-packages/dac (where Debian's python3 looks).
#
# The module is built for the Python the plots run with (DAC_PYTHON_EXECUTABLE,
# diagrams/experiments: the first python3 that has numpy and matplotlib, Debian's), not whatever
# python3 is first on PATH. Without pybind11 (pybind11-dev) the module is skipped.
# A sanitized build (the asan preset) is skipped too: its module would need the sanitizer
# runtime preloaded into python3.
if(CMAKE_CXX_FLAGS MATCHES "-fsanitize")
  message(STATUS "dac: sanitized build, the Python module is not built")
  set(DAC_PYTHON_MODULE OFF CACHE INTERNAL "")
  return()
endif()
set(PYBIND11_FINDPYTHON ON)
set(Python_EXECUTABLE ${DAC_PYTHON_EXECUTABLE})
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "dac: pybind11 not found, the Python module is not built (DAC_WITH_PYTHON)")
  set(DAC_PYTHON_MODULE OFF CACHE INTERNAL "")
  return()
endif()
set(DAC_PYTHON_MODULE ON CACHE INTERNAL "Whether the Python module dac is built")
set(_package_dir ${PROJECT_BINARY_DIR}/python/dac)
pybind11_add_module(dac_python MODULE NO_EXTRAS
  module.cpp framework_py.cpp leaf_system_py.cpp analysis_py.cpp primitives_py.cpp
  constraints_py.cpp multibody_py.cpp control_py.cpp experiments_py.cpp
  visualization_py.cpp plant_py.cpp)
target_link_libraries(dac_python PRIVATE dac::framework dac::analysis dac::primitives
                                         dac::realtime dac::constraints dac::constraint_blocks
                                         dac::experiments dac::campaigns dac::campaign_engine
                                         dac::multibody dac::control dac::diagrams
                                         dac::replay_codec)
# The browser viewer from a script (dac.Viewer) when the build has it (DAC_WITH_VIEWER).
if(TARGET dac_viewer_server)
  target_sources(dac_python PRIVATE viewer_py.cpp)
  target_link_libraries(dac_python PRIVATE dac::visualization dac::viewer_server)
  target_compile_definitions(dac_python PRIVATE DAC_PYTHON_WITH_VIEWER=1)
else()
  target_compile_definitions(dac_python PRIVATE DAC_PYTHON_WITH_VIEWER=0)
endif()
# SimbodyPlant when the build has dac::simbody (its header has no Simbody type).
if(TARGET dac_simbody)
  target_link_libraries(dac_python PRIVATE dac::simbody)
  target_compile_definitions(dac_python PRIVATE DAC_PYTHON_WITH_SIMBODY=1)
else()
  target_compile_definitions(dac_python PRIVATE DAC_PYTHON_WITH_SIMBODY=0)
endif()
# SUNDIALS ahead of everything (systems/README.md: Simbody's copies of N_V* must not win).
dac_link_executable(dac_python)
set_target_properties(dac_python PROPERTIES OUTPUT_NAME _dac LIBRARY_OUTPUT_DIRECTORY ${_package_dir})
# pybind11's headers are not dac's code: their shadowing and casts are not errors here; nor is
# GCC 12's maybe-uninitialized inside Eigen's moves of fixed-size vectors held by pybind11's
# argument casters (a false positive, as DAC_TEST_GCC12_O1_FALSE_POSITIVES in DacHelpers.cmake).
target_compile_options(dac_python PRIVATE -Wno-shadow -Wno-old-style-cast -Wno-maybe-uninitialized)

set(_python_files __init__.py studies.py)
foreach(f ${_python_files})
  configure_file(dac/${f} ${_package_dir}/${f} COPYONLY)
endforeach()

set(DAC_PYTHON_INSTALL_DIR "lib/python3/dist-packages" CACHE STRING
    "Where the Python package dac is installed, relative to the prefix")
install(TARGETS dac_python LIBRARY DESTINATION ${DAC_PYTHON_INSTALL_DIR}/dac COMPONENT development)
list(TRANSFORM _python_files PREPEND ${_package_dir}/)
install(FILES ${_python_files} DESTINATION ${DAC_PYTHON_INSTALL_DIR}/dac COMPONENT development)
