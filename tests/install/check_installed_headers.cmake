# cmake -P script: the headers installed under PREFIX/include are exactly the public headers of
# the source tree, and no public header includes a header that is not public.
#   -DPREFIX -DSOURCE_DIR -DFOLDERS=<the include folders, e.g. systems;diagrams;hardware>
# Public: every header file (.h and the other header extensions, so that one the install rule
# does not copy is caught) of SOURCE_DIR/<folder>/ outside an internal/ folder, installed as
# include/dac/<folder>/... .
cmake_minimum_required(VERSION 3.25)  # the policies of a script run with -P
file(REAL_PATH "${PREFIX}" PREFIX)
file(REAL_PATH "${SOURCE_DIR}" SOURCE_DIR)
set(include_dir ${PREFIX}/include)
if(NOT IS_DIRECTORY ${include_dir}/dac)
  message(FATAL_ERROR "${include_dir}/dac does not exist: install.Prefix did not install headers")
endif()
file(GLOB_RECURSE installed LIST_DIRECTORIES false RELATIVE ${include_dir} ${include_dir}/*)

set(public)
foreach(folder ${FOLDERS})
  set(patterns)
  foreach(ext h hh hpp hxx inl ipp tpp)
    list(APPEND patterns ${SOURCE_DIR}/${folder}/*.${ext})
  endforeach()
  file(GLOB_RECURSE headers LIST_DIRECTORIES false RELATIVE ${SOURCE_DIR} ${patterns})
  list(FILTER headers EXCLUDE REGEX "(^|/)internal/")
  list(TRANSFORM headers PREPEND dac/)
  list(APPEND public ${headers})
endforeach()
list(SORT installed)
list(SORT public)

set(not_installed ${public})
list(REMOVE_ITEM not_installed ${installed})
set(not_public ${installed})
list(REMOVE_ITEM not_public ${public})
set(problems)
foreach(header ${not_installed})
  string(APPEND problems "\n  public header not installed: ${header}")
endforeach()
foreach(header ${not_public})
  string(APPEND problems "\n  installed, but not a public header of the source tree: ${header}")
endforeach()

# Every #include "dac/..." / <dac/...> of a public header names a public header.
foreach(header ${public})
  string(REGEX REPLACE "^dac/" "" path ${header})
  file(STRINGS ${SOURCE_DIR}/${path} lines REGEX "^[ \t]*#[ \t]*include[ \t]*[<\"]dac/")
  foreach(line ${lines})
    string(REGEX MATCH "[<\"](dac/[^>\"]+)[>\"]" _ "${line}")
    if(NOT CMAKE_MATCH_1 IN_LIST public)
      string(APPEND problems "\n  ${path} includes ${CMAKE_MATCH_1}, which is not a public header")
    endif()
  endforeach()
endforeach()

list(LENGTH public count)
if(problems)
  message(FATAL_ERROR "the installed headers are not the ${count} public headers of the source "
                      "tree (cmake/DacInstall.cmake installs the .h outside internal/):${problems}")
endif()
message(STATUS "${count} headers installed, exactly the public headers of the source tree")
