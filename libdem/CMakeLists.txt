# libdem: the DEM engine, its scenes and the checkpoint format it writes.
add_library(dem
  core/cell.cpp
  force/neighbours.cpp
  force/forces.cpp
  force/pair_sweep_scalar.cpp
  force/pair_sweep_avx2.cpp
  force/pair_sweep_avx512.cpp
  force/pair_gather_avx2.cpp
  parallel/team.cpp
  parallel/cpu_use.cpp
  engine/observables.cpp
  engine/engine.cpp
  engine/drift_scalar.cpp
  engine/drift_avx512.cpp
  protocol/servo.cpp
  protocol/scene.cpp
  protocol/stages.cpp
  protocol/triaxial.cpp
  protocol/simulation.cpp
  protocol/run_folder.cpp
  protocol/resume_check.cpp
  protocol/probe.cpp
  protocol/import_packing.cpp
  io/packing_arrays.cpp
  io/packing_lammps.cpp
  io/export_vtkhdf.cpp
  io/export_lammps.cpp
  io/export_h5md.cpp
  io/checkpoint.cpp
  io/history.cpp
  io/h5_util.cpp
  io/atomic_file.cpp
  io/text_file.cpp
)
# Installed, the headers sit under include/granstiff (libdem/..., libstiff/... as in the tree).
target_compile_features(dem PUBLIC cxx_std_20)
target_include_directories(dem PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>
                                      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/granstiff>)
target_link_libraries(dem PUBLIC Eigen3::Eigen OpenMP::OpenMP_CXX PRIVATE PkgConfig::TOMLPP ${HDF5_C_LIBRARIES} ZLIB::ZLIB)
target_include_directories(dem PRIVATE ${HDF5_C_INCLUDE_DIRS} ${GRANSTIFF_GENERATED_DIR})
add_dependencies(dem git_hash)
target_compile_definitions(dem PRIVATE
  GRANSTIFF_VERSION="${PROJECT_VERSION}"
  GRANSTIFF_BUILD_FLAGS="${CMAKE_BUILD_TYPE} ${CMAKE_CXX_FLAGS_RELEASE}")
target_compile_options(dem PRIVATE -Wall -Wextra)
# sqrt is correctly rounded either way; without errno to set it is a pure instruction the
# compiler may share between the Hertz force and the stiffnesses (bit-exact, unlike -ffast-math).
target_compile_options(dem PRIVATE -fno-math-errno)
# The pair sweep, once per instruction set; forces.cpp picks one at run time by the CPU's
# features. No FMA contraction anywhere in them: every kernel then computes bitwise what the
# scalar one does (the choice of kernel never changes a result).
set_source_files_properties(force/pair_sweep_scalar.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# GCC 12 warns "may be used uninitialized" inside its own intrinsics (gathers, sqrt, conversions
# start from an _mm*_undefined_* source): false positives, silenced for these files.
set_source_files_properties(force/pair_sweep_avx2.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")
set_source_files_properties(force/pair_gather_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-ffp-contract=off")
set_source_files_properties(engine/drift_scalar.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
set_source_files_properties(engine/drift_avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")
set_source_files_properties(force/pair_sweep_avx512.cpp PROPERTIES COMPILE_OPTIONS
  "-mavx512f;-mavx2;-ffp-contract=off;-Wno-maybe-uninitialized")

# The interface (docs/design.md "Public and internal headers"): what a user of libdem includes.
# The internal set is the engine's own machinery; tests/layout checks that no public header
# includes it.
set(dem_public_headers
  core/vec.hpp core/voigt.hpp core/cell.hpp core/particles.hpp core/state.hpp
  contact/contact_law.hpp contact/hertz_mindlin.hpp contact/kinematics.hpp contact/real.hpp contact/v3.hpp
  contact/twist_series.hpp
  force/neighbours.hpp force/forces.hpp
  engine/engine.hpp engine/observables.hpp
  protocol/scene.hpp protocol/servo.hpp protocol/stages.hpp protocol/simulation.hpp protocol/probe.hpp protocol/import_packing.hpp
  io/packing_arrays.hpp io/packing_lammps.hpp io/export_vtkhdf.hpp io/export_lammps.hpp io/export_h5md.hpp
  io/checkpoint.hpp io/history.hpp io/atomic_file.hpp io/text_file.hpp)
set(dem_internal_headers
  force/pair_sweep.hpp force/workspace.hpp force/simd/pair_kernel.hpp force/simd/pack_scalar.hpp force/simd/pack_avx2.hpp
  force/simd/pack_avx512.hpp
  parallel/team.hpp parallel/cpu_use.hpp parallel/reduce.hpp
  engine/drift.hpp
  protocol/stage_tools.hpp protocol/run_folder.hpp protocol/resume_check.hpp
  io/h5_util.hpp)
list(TRANSFORM dem_public_headers PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(TRANSFORM dem_internal_headers PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
target_sources(dem
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES ${dem_public_headers}
  PRIVATE FILE_SET internal TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES ${dem_internal_headers})

# The installed package's name for it (granstiff::dem, cmake/granstiff_install.cmake); PIC because
# the Python module links it into a shared object.
add_library(granstiff::dem ALIAS dem)
set_target_properties(dem PROPERTIES EXPORT_NAME dem OUTPUT_NAME granstiff_dem POSITION_INDEPENDENT_CODE ON)
# PIC code that no one interposes: calls within the library stay direct and inlinable.
target_compile_options(dem PRIVATE -fno-semantic-interposition)
install(TARGETS dem EXPORT granstiffTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/granstiff)
