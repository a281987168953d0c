# [scale] `cmake --install build --prefix PREFIX` (docs/architecture.md, Installing):
#   PREFIX/bin/tagforge                          the CLI
#   PREFIX/lib/libtagforge_*.a                   the libraries (static)
#   PREFIX/include/{core,geometry,em,...}/*.h    the public headers, in their source layout,
#   PREFIX/include/tagforge/version.h            and the generated version header
#   PREFIX/lib/cmake/tagforge/                   tagforgeConfig.cmake, its version file and the
#                                                export set: tagforge::core, tagforge::geometry,
#                                                tagforge::solid, tagforge::em, tagforge::readout,
#                                                tagforge::design, tagforge::report, tagforge::cli
#   PREFIX/${TAGFORGE_PYTHON_INSTALL_DIR}/       the Python module, when it is built
# The libraries are static, so their private dependencies (assimp, Embree, OpenMP, CGAL, FFTW3,
# nanoflann) are link dependencies of a consumer: tagforgeConfig.cmake finds them again.
include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

set(TAGFORGE_INSTALL_CMAKEDIR ${CMAKE_INSTALL_LIBDIR}/cmake/tagforge CACHE STRING
    "Where tagforgeConfig.cmake is installed (relative to the prefix)")
set(TAGFORGE_PYTHON_INSTALL_DIR ${CMAKE_INSTALL_LIBDIR}/python3/dist-packages CACHE STRING
    "Where the Python module is installed (relative to the prefix)")

# Every library that exists in this build, by its namespaced name (tagforge_em -> tagforge::em).
# tagforge_warnings is INTERFACE and only linked privately: it goes into the export set because
# static libraries name it in their link interface, but it carries no usage requirements there.
set(tf_install_targets tagforge_warnings)
foreach(lib core geometry solid em readout calibrate design report)
  if(TARGET tagforge_${lib})
    set_target_properties(tagforge_${lib} PROPERTIES EXPORT_NAME ${lib})
    list(APPEND tf_install_targets tagforge_${lib})
  endif()
endforeach()
set_target_properties(tagforge_warnings PROPERTIES EXPORT_NAME warnings)
if(TARGET tagforge)
  set_target_properties(tagforge PROPERTIES EXPORT_NAME cli)
  list(APPEND tf_install_targets tagforge)
endif()

# Optional dependencies appear in the config only when a library links them (the [scale] MPI
# sweeps link MPI when it is found): scan the link lists of what is installed.
set(TAGFORGE_CONFIG_NEEDS_MPI OFF)
foreach(t ${tf_install_targets})
  get_target_property(tf_libs ${t} LINK_LIBRARIES)
  get_target_property(tf_ilibs ${t} INTERFACE_LINK_LIBRARIES)
  if("${tf_libs};${tf_ilibs}" MATCHES "MPI::")
    set(TAGFORGE_CONFIG_NEEDS_MPI ON)
  endif()
endforeach()

install(TARGETS ${tf_install_targets}
  EXPORT tagforgeTargets
  RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR}
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# Headers keep their folders: consumers write #include "em/sweep.h" like the sources do.
foreach(dir core geometry em readout design report)
  if(IS_DIRECTORY ${PROJECT_SOURCE_DIR}/${dir})
    install(DIRECTORY ${PROJECT_SOURCE_DIR}/${dir}/ DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/${dir}
      FILES_MATCHING PATTERN "*.h")
  endif()
endforeach()
install(FILES ${CMAKE_BINARY_DIR}/generated/tagforge/version.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/tagforge)

install(EXPORT tagforgeTargets NAMESPACE tagforge:: DESTINATION ${TAGFORGE_INSTALL_CMAKEDIR})
configure_package_config_file(${PROJECT_SOURCE_DIR}/cmake/tagforgeConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/tagforgeConfig.cmake
  INSTALL_DESTINATION ${TAGFORGE_INSTALL_CMAKEDIR})
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/tagforgeConfigVersion.cmake
  VERSION ${PROJECT_VERSION} COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/tagforgeConfig.cmake ${CMAKE_BINARY_DIR}/cmake/tagforgeConfigVersion.cmake
  DESTINATION ${TAGFORGE_INSTALL_CMAKEDIR})

if(TARGET tagforge_python)
  install(TARGETS tagforge_python LIBRARY DESTINATION ${TAGFORGE_PYTHON_INSTALL_DIR})
endif()
