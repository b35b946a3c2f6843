# libdem: the DEM engine, its scenes and the checkpoint format it writes.
add_library(dem
  cell.cpp
  neighbours.cpp
  forces.cpp
  observables.cpp
  engine.cpp
  servo.cpp
  scene.cpp
  stages.cpp
  triaxial.cpp
  checkpoint.cpp
  history.cpp
  h5_util.cpp
  simulation.cpp
  probe.cpp
)
target_include_directories(dem PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE PkgConfig::TOMLPP ${HDF5_C_LIBRARIES})
target_include_directories(dem PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(dem PRIVATE
  GRANSTIFF_VERSION="${PROJECT_VERSION}"
  GRANSTIFF_GIT_HASH="${GRANSTIFF_GIT_HASH}"
  GRANSTIFF_BUILD_FLAGS="${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
target_compile_options(dem PRIVATE -Wall -Wextra)
# sqrt is correctly rounded either way; without errno to set it is a pure instruction the
# compiler may share between the Hertz force and the stiffnesses (bit-exact, unlike -ffast-math).
target_compile_options(dem PRIVATE -fno-math-errno)
