# The Python module's tests (pytest, label python): one test_*_py.py per bound area of
# diagrams/python, run by the Python the module is built for (DAC_PYTHON_EXECUTABLE) with the
# build tree's package on PYTHONPATH. python_twin builds the same diagrams in C++ for the
# bit-for-bit comparisons.
if(NOT DAC_PYTHON_MODULE)
  return()
endif()
add_executable(dac_python_twin python_twin.cpp)
dac_link_executable(dac_python_twin dac::framework dac::analysis dac::primitives)

# The example program whose log run_experiment must reproduce (test_experiments_py.py skips that
# comparison without the examples).
set(_planar_unknown "")
if(TARGET dac_planar_unknown)
  set(_planar_unknown $<TARGET_FILE:dac_planar_unknown>)
endif()
set(_areas framework analysis primitives leaf_system constraints control experiments visualization
           plant)
if(TARGET dac_viewer_server)
  list(APPEND _areas viewer)  # dac.Viewer: only in a build with the viewer
endif()
foreach(area ${_areas})
  add_test(NAME python.${area}
           COMMAND ${DAC_PYTHON_EXECUTABLE} -m pytest -q -p no:cacheprovider
                   ${CMAKE_CURRENT_SOURCE_DIR}/test_${area}_py.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python.${area} PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python:${CMAKE_CURRENT_SOURCE_DIR};DAC_PYTHON_TWIN=$<TARGET_FILE:dac_python_twin>;PYTHONDONTWRITEBYTECODE=1;DAC_PLANAR_UNKNOWN=${_planar_unknown}")
endforeach()
