# cmake -P script: every header installed under PREFIX/include compiles on its own. A generated
# project finds dac in PREFIX only and compiles, with -fsyntax-only, JOBS at a time:
#   - one translation unit holding every installed header: all of them against the prefix's
#     include directories and usage requirements alone, and together (no clashes);
#   - one translation unit per header, holding `#include <dac/...>` and nothing else, for every
#     header that the build has not already compiled on its own: a header whose source file
#     (the same path, .cpp) is in the build (BUILD_DIR/compile_commands.json) and includes it
#     first, with only blank and // comment lines before, was compiled alone at the head of that
#     translation unit.
# Every header that fails is named. No include directory of the compile command may lie in the
# source or build tree other than the prefix's own.
#   -DPREFIX -DWORK_DIR -DSOURCE_DIR -DBUILD_DIR -DJOBS -DGENERATOR -DCXX_FLAGS
cmake_minimum_required(VERSION 3.25)  # the policies of a script run with -P
file(REAL_PATH "${PREFIX}" PREFIX)
file(REAL_PATH "${SOURCE_DIR}" SOURCE_DIR)
file(REAL_PATH "${BUILD_DIR}" BUILD_DIR)
get_filename_component(WORK_DIR "${WORK_DIR}" ABSOLUTE)
file(REMOVE_RECURSE ${WORK_DIR})
file(GLOB_RECURSE headers LIST_DIRECTORIES false RELATIVE ${PREFIX}/include
     ${PREFIX}/include/dac/*)
list(SORT headers)
list(LENGTH headers count)
if(count EQUAL 0)
  message(FATAL_ERROR "no headers under ${PREFIX}/include/dac")
endif()

# True (in `out`) if SOURCE_DIR has the header's source file, the build compiles it (it is in
# BUILD_DIR/compile_commands.json), and it includes the header first.
file(READ ${BUILD_DIR}/compile_commands.json build_commands)
function(compiled_first_by_its_source header out)
  set(${out} FALSE PARENT_SCOPE)
  string(REGEX REPLACE "^dac/(.*)\\.h$" "${SOURCE_DIR}/\\1.cpp" source "${header}")
  if(NOT source MATCHES "\\.cpp$" OR NOT EXISTS "${source}")
    return()
  endif()
  string(FIND "${build_commands}" "\"file\": \"${source}\"" compiled)
  if(compiled EQUAL -1)
    return()
  endif()
  # The first line that is neither blank nor a // comment.
  file(STRINGS "${source}" first REGEX "^[ \t]*([^ \t/]|/[^/])" LIMIT_COUNT 1)
  if(first STREQUAL "#include \"${header}\"")
    set(${out} TRUE PARENT_SCOPE)
  endif()
endfunction()

set(sources tu/all_headers.cpp)
set(all_includes)
set(alone 0)
foreach(header ${headers})
  string(APPEND all_includes "#include <${header}>\n")
  compiled_first_by_its_source(${header} proven)
  if(proven)
    continue()
  endif()
  set(source tu/${header}.cpp)  # tu/dac/systems/x/y.h.cpp
  file(WRITE ${WORK_DIR}/project/${source} "#include <${header}>\n")
  list(APPEND sources ${source})
  math(EXPR alone "${alone} + 1")
endforeach()
file(WRITE ${WORK_DIR}/project/tu/all_headers.cpp "${all_includes}")
list(JOIN sources "\n    " sources)
file(WRITE ${WORK_DIR}/project/CMakeLists.txt "\
cmake_minimum_required(VERSION 3.25)
project(dac_header_check CXX)
find_package(dac REQUIRED CONFIG PATHS \"${PREFIX}\" NO_DEFAULT_PATH)
# No CMAKE_CXX_STANDARD: the package itself must ask for the language level its headers need.
add_library(dac_headers OBJECT
    ${sources})
target_link_libraries(dac_headers PRIVATE dac::dac)
target_compile_options(dac_headers PRIVATE -fsyntax-only)
")

execute_process(
  COMMAND ${CMAKE_COMMAND} -S ${WORK_DIR}/project -B ${WORK_DIR}/build -G ${GENERATOR}
          -DCMAKE_BUILD_TYPE=Release -DCMAKE_EXPORT_COMPILE_COMMANDS=ON
          -DCMAKE_FIND_PACKAGE_NO_PACKAGE_REGISTRY=ON "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}"
  RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  message(FATAL_ERROR "configuring the header check project failed (${result}):\n${out}\n${err}")
endif()

# Only the prefix: no include directory inside the source tree or the build tree (where the
# prefix itself lives) other than the prefix's.
file(READ ${WORK_DIR}/build/compile_commands.json commands)
string(JSON command GET "${commands}" 0 command)  # one target: every unit has the same flags
string(REGEX MATCHALL "(-I|-isystem |-iquote )[^ ]+" flags "${command}")
foreach(flag ${flags})
  string(REGEX REPLACE "^(-I|-isystem |-iquote )" "" dir "${flag}")
  file(REAL_PATH ${dir} dir)
  string(FIND "${dir}/" "${PREFIX}/" in_prefix)
  string(FIND "${dir}/" "${SOURCE_DIR}/" in_source)
  string(FIND "${dir}/" "${BUILD_DIR}/" in_build)
  if(NOT in_prefix EQUAL 0 AND (in_source EQUAL 0 OR in_build EQUAL 0))
    message(FATAL_ERROR "the header check compiles with ${flag}, outside the prefix ${PREFIX}")
  endif()
endforeach()

if(GENERATOR MATCHES "Ninja")
  set(keep_going -k 0)
else()
  set(keep_going -k)
endif()
execute_process(COMMAND ${CMAKE_COMMAND} --build ${WORK_DIR}/build --parallel ${JOBS} --
                        ${keep_going}
                RESULT_VARIABLE result OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT result EQUAL 0)
  # The failed objects: Ninja prints "FAILED: CMakeFiles/dac_headers.dir/tu/dac/x/y.h.cpp.o",
  # Make "*** [CMakeFiles/dac_headers.dir/build.make:76: CMakeFiles/.../tu/dac/x/y.h.cpp.o] Error".
  string(REGEX MATCHALL "(FAILED: |\\*\\*\\* \\[)[^\n]*tu/dac/[^ \t\r\n]+\\.cpp\\.o"
         failed "${out}\n${err}")
  list(TRANSFORM failed REPLACE "^.*tu/(dac/[^ \t\r\n]+)\\.cpp\\.o$" "\\1")
  list(REMOVE_DUPLICATES failed)
  list(SORT failed)
  list(LENGTH failed failed_count)
  list(JOIN failed "\n  " failed_list)
  set(what "")
  if(out MATCHES "tu/all_headers\\.cpp\\.o" OR err MATCHES "tu/all_headers\\.cpp\\.o")
    string(CONCAT what "the translation unit of all ${count} installed headers together does not "
                       "compile against ${PREFIX}\n")
  endif()
  if(failed_count GREATER 0)
    string(APPEND what "${failed_count} of the ${alone} installed headers compiled alone do not "
                       "compile on their own (#include <header> alone, against ${PREFIX}):\n  "
                       "${failed_list}\n")
  endif()
  message(FATAL_ERROR "${what}\n${out}\n${err}")
endif()
math(EXPR by_source "${count} - ${alone}")
message(STATUS "all ${count} installed headers compile together against the prefix; ${alone} "
               "alone here, ${by_source} alone at the head of their own source file in the build")
