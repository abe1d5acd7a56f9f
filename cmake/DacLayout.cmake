# The include layout. <dac/F/...> is the source folder F/ for each F in DAC_INCLUDE_FOLDERS, the
# library's folders; nothing else of the repository is includable as dac/. In the build tree
# <build>/include/dac holds one link per folder; the install copies the public headers of the same
# folders (cmake/DacInstall.cmake): every .h outside an internal/ folder.
set(DAC_INCLUDE_FOLDERS systems diagrams hardware)

# dac_create_include_tree(<include_dir> <source_dir>): makes <include_dir>/dac a directory holding
# only the links <include_dir>/dac/F -> <source_dir>/F for the folders of DAC_INCLUDE_FOLDERS that
# exist. <include_dir> is what targets put on their include path.
function(dac_create_include_tree include_dir source_dir)
  set(dac_dir ${include_dir}/dac)
  if(IS_SYMLINK ${dac_dir})  # a link of the whole source root: removes the link only
    file(REMOVE ${dac_dir})
  endif()
  file(MAKE_DIRECTORY ${dac_dir})
  file(GLOB entries LIST_DIRECTORIES true RELATIVE ${dac_dir} ${dac_dir}/*)
  foreach(entry ${entries})
    if(NOT entry IN_LIST DAC_INCLUDE_FOLDERS AND IS_SYMLINK ${dac_dir}/${entry})
      file(REMOVE ${dac_dir}/${entry})
    endif()
  endforeach()
  foreach(folder ${DAC_INCLUDE_FOLDERS})
    if(IS_DIRECTORY ${source_dir}/${folder})
      file(CREATE_LINK ${source_dir}/${folder} ${dac_dir}/${folder} SYMBOLIC)
    endif()
  endforeach()
endfunction()
