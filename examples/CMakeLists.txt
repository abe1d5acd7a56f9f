# The examples include their shared code as "examples/common/...": their include path
# (DAC_EXAMPLES_INCLUDE_DIR, added by the libraries of common/) holds that one link, so the rest
# of the repository is not includable from them.
set(DAC_EXAMPLES_INCLUDE_DIR ${CMAKE_CURRENT_BINARY_DIR}/include)
file(MAKE_DIRECTORY ${DAC_EXAMPLES_INCLUDE_DIR}/examples)
file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/common ${DAC_EXAMPLES_INCLUDE_DIR}/examples/common
     SYMBOLIC)

# Shared helpers first, then every example folder with a CMakeLists.txt.
add_subdirectory(common)
file(GLOB _example_dirs LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir ${_example_dirs})
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt AND NOT dir MATCHES "/common$")
    add_subdirectory(${dir})
  endif()
endforeach()

# The README's main job: the flagship simulation (the paper's LWR experiment, 30 s) into
# <source>/out: log, summary, plots and the diagram picture.
set(DAC_FLAGSHIP_OUT ${PROJECT_SOURCE_DIR}/out)
add_custom_target(run_flagship
  COMMAND dac_lwr_phantom --duration 30 --out ${DAC_FLAGSHIP_OUT}
  DEPENDS dac_lwr_phantom USES_TERMINAL
  COMMENT "Running the flagship simulation: dac_lwr_phantom for 30 s into ${DAC_FLAGSHIP_OUT}")
