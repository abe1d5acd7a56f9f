# dac_bench_python: what a block written in Python costs per call, against the same block in C++
# in the same run (an embedded interpreter drives both through the module dac).
if(DAC_PYTHON_MODULE)
  set(PYBIND11_FINDPYTHON ON)
  set(Python_EXECUTABLE ${DAC_PYTHON_EXECUTABLE})
  find_package(pybind11 CONFIG REQUIRED)
  dac_add_benchmark(dac_bench_python
    SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/python_bench.cpp
    LIBS pybind11::embed dac::experiments)
  target_compile_definitions(dac_bench_python PRIVATE
    DAC_PYTHON_PACKAGE_DIR="${PROJECT_BINARY_DIR}/python"
    DAC_PYTHON_EXAMPLES_DIR="${PROJECT_SOURCE_DIR}/examples/python")
  target_compile_options(dac_bench_python PRIVATE -Wno-shadow -Wno-old-style-cast)
  add_dependencies(dac_bench_python dac_python)
endif()
