# Order matters: a folder may only use the folders above it.
foreach(dir framework analysis primitives constraints multibody control visualization)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
