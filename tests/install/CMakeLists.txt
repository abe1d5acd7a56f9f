# The installed package, checked from a scratch prefix (label install):
#   install.Prefix                          installs the component "development" (headers,
#                                           libraries, CMake package, models) into the prefix;
#                                           the fixture the three tests below share
#   install.InstalledHeadersArePublic       the installed headers are exactly the public headers
#                                           of the source tree (every .h of systems/, diagrams/,
#                                           hardware/ outside internal/), and a public header
#                                           includes only public headers
#   install.EveryHeaderCompilesStandalone   every installed header compiled (-fsyntax-only)
#                                           against the prefix's find_package(dac) + dac::dac:
#                                           all together in one translation unit, and each alone
#                                           (#include <dac/...h>) unless the build already
#                                           compiled it alone, first in its own source file
#   install.DownstreamProjectBuildsAndRuns  a tiny project with find_package(dac) and
#                                           target_link_libraries(app dac::dac), built and run;
#                                           its second program runs the three scenarios and
#                                           writes a run's files and plots under strace, which
#                                           must show nothing opened in the repository
#                                           (models, template, plot scripts are embedded)
#   install.PythonModuleImports             (with the Python module) `import dac` from the prefix's
#                                           lib/python3/dist-packages alone, outside the build
#                                           tree, builds and simulates a diagram
# The projects get this build's global compiler and linker flags: a program linking the asan
# preset's instrumented libraries needs the sanitizer runtime too.
set(_work ${CMAKE_CURRENT_BINARY_DIR}/work)
find_program(DAC_STRACE strace REQUIRED)  # Debian: strace (cmake/install-deps.sh)
set(_prefix ${_work}/prefix)

add_test(NAME install.Prefix
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DPREFIX=${_prefix}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/install_prefix.cmake)
set_tests_properties(install.Prefix PROPERTIES FIXTURES_SETUP dac_install TIMEOUT 120
                                               LABELS install)

add_test(NAME install.InstalledHeadersArePublic
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${_prefix} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                 "-DFOLDERS=${DAC_INCLUDE_FOLDERS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/check_installed_headers.cmake)
set_tests_properties(install.InstalledHeadersArePublic PROPERTIES
                     FIXTURES_REQUIRED dac_install TIMEOUT 60 LABELS install)

# Its build runs two compilers at once: PROCESSORS 2 keeps ctest -j2 from adding a test beside it.
add_test(NAME install.EveryHeaderCompilesStandalone
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${_prefix} -DWORK_DIR=${_work}/headers
                 -DSOURCE_DIR=${PROJECT_SOURCE_DIR} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DJOBS=2
                 -DGENERATOR=${CMAKE_GENERATOR} "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/compile_headers.cmake)
set_tests_properties(install.EveryHeaderCompilesStandalone PROPERTIES
                     FIXTURES_REQUIRED dac_install PROCESSORS 2 TIMEOUT 600 LABELS install)

add_test(NAME install.DownstreamProjectBuildsAndRuns
         COMMAND ${CMAKE_COMMAND} -DPREFIX=${_prefix}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/downstream
                 -DWORK_DIR=${_work}/downstream -DGENERATOR=${CMAKE_GENERATOR}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINKER_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -DPROJECT_DIR=${PROJECT_SOURCE_DIR} -DSTRACE=${DAC_STRACE}
                 -DTHREE_JS_DIR=${DAC_THREE_JS_DIR} -DWITH_VIEWER=${DAC_WITH_VIEWER}
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/run_downstream.cmake)
set_tests_properties(install.DownstreamProjectBuildsAndRuns PROPERTIES
                     FIXTURES_REQUIRED dac_install TIMEOUT 600 LABELS install)

if(DAC_PYTHON_MODULE)
  add_test(NAME install.PythonModuleImports
           COMMAND ${DAC_PYTHON_EXECUTABLE} -c
                   "import dac, numpy as np; assert dac.__file__.startswith('${_prefix}/'), dac.__file__; b = dac.DiagramBuilder(); s = b.AddSystem(dac.Sine(1.0, 1.0, 0.0, 1)); l = b.AddSystem(dac.VectorLogger(1, 0.01)); b.Connect(s.get_value_output_port(), l.get_input_port()); sim = dac.Simulator(b.Build()); sim.AdvanceTo(0.1); assert l.GetLog(l.GetMyContextFromRoot(sim.get_context())).num_samples() == 11; print(dac.__file__)"
           WORKING_DIRECTORY ${_work})
  set_tests_properties(install.PythonModuleImports PROPERTIES
                       FIXTURES_REQUIRED dac_install TIMEOUT 60 LABELS "install;python"
                       ENVIRONMENT "PYTHONPATH=${_prefix}/${DAC_PYTHON_INSTALL_DIR};PYTHONNOUSERSITE=1")
endif()
