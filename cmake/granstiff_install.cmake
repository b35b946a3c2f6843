# `cmake --install build --prefix P`: the command line with its figure scripts (it looks for them
# next to itself), the libraries with their public headers, and the CMake package granstiff
# (find_package(granstiff) -> granstiff::dem, granstiff::stiff).
include(CMakePackageConfigHelpers)

install(TARGETS granstiff RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(PROGRAMS ${CMAKE_BINARY_DIR}/bin/granstiff_plot_run.py ${CMAKE_BINARY_DIR}/bin/granstiff_pipeline_report.py
        DESTINATION ${CMAKE_INSTALL_BINDIR})

set(granstiff_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/granstiff)
install(EXPORT granstiffTargets NAMESPACE granstiff:: DESTINATION ${granstiff_cmake_dir})
configure_package_config_file(${CMAKE_CURRENT_LIST_DIR}/granstiffConfig.cmake.in
  ${CMAKE_BINARY_DIR}/cmake/granstiffConfig.cmake INSTALL_DESTINATION ${granstiff_cmake_dir})
# 0.x: a minor version may change the interface, so only the same minor version is compatible.
write_basic_package_version_file(${CMAKE_BINARY_DIR}/cmake/granstiffConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/cmake/granstiffConfig.cmake ${CMAKE_BINARY_DIR}/cmake/granstiffConfigVersion.cmake
        DESTINATION ${granstiff_cmake_dir})
install(FILES ${PROJECT_SOURCE_DIR}/LICENSE ${PROJECT_SOURCE_DIR}/CITATION.cff DESTINATION ${CMAKE_INSTALL_DOCDIR})
