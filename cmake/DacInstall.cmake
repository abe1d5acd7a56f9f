# Installs headers, libraries and the exported CMake package: find_package(dac) + dac::dac.
# All of it is the install component "development" (the example executables are not), so
# `cmake --install <build> --component development` needs only the libraries built.
include(CMakePackageConfigHelpers)

# The public headers: every .h of the include folders (cmake/DacLayout.cmake) outside an internal/
# folder, at include/dac/<folder>/... . A public header includes only public headers; internal/
# holds what only .cpp files and tests include. tests/install checks both.
foreach(dir ${DAC_INCLUDE_FOLDERS})
  if(EXISTS ${PROJECT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir} DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/dac
            COMPONENT development
            FILES_MATCHING PATTERN "*.h"
            PATTERN "internal" EXCLUDE
            PATTERN "models" EXCLUDE)  # no headers: the models go to share/dac/models
  endif()
endforeach()
if(EXISTS ${PROJECT_SOURCE_DIR}/systems/multibody/models)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/systems/multibody/models
          DESTINATION ${CMAKE_INSTALL_DATADIR}/dac COMPONENT development)
endif()

get_property(_dac_targets GLOBAL PROPERTY DAC_EXPORTED_TARGETS)
install(TARGETS ${_dac_targets} EXPORT dacTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT development)
install(EXPORT dacTargets NAMESPACE dac:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dac
        COMPONENT development)

configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/dacConfig.cmake.in
                              ${PROJECT_BINARY_DIR}/dacConfig.cmake
                              INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dac)
write_basic_package_version_file(${PROJECT_BINARY_DIR}/dacConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${PROJECT_BINARY_DIR}/dacConfig.cmake ${PROJECT_BINARY_DIR}/dacConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/dac COMPONENT development)
