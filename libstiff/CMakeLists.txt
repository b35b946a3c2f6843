# libstiff: contact network -> sparse stiffness -> A_ijkl -> symmetry diagnostics.
# SuiteSparse 5 (Debian) ships no CMake config: find its headers and libraries directly.
find_path(SUITESPARSE_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse REQUIRED)
set(SUITESPARSE_LIBRARIES)
foreach(lib cholmod umfpack amd colamd suitesparseconfig)
  find_library(SUITESPARSE_${lib}_LIBRARY ${lib} REQUIRED)
  list(APPEND SUITESPARSE_LIBRARIES ${SUITESPARSE_${lib}_LIBRARY})
endforeach()

# MUMPS, sequential (Debian libmumps-seq-dev): the LU of the non-symmetric K.
find_path(MUMPS_INCLUDE_DIR dmumps_c.h REQUIRED)
find_library(MUMPS_dmumps_LIBRARY dmumps_seq REQUIRED)
find_library(MUMPS_common_LIBRARY mumps_common_seq REQUIRED)

add_library(stiff
  network/network.cpp
  network/network_checkpoint.cpp
  network/plausibility.cpp
  network/rattlers.cpp
  network/floppy.cpp
  assembly/contact_jacobian.cpp
  assembly/assembly.cpp
  linear/backend.cpp
  linear/cholmod_factor.cpp
  linear/umfpack_factor.cpp
  linear/eigen_factor.cpp
  linear/mumps_factor.cpp
  linear/iterative.cpp
  linear/gmres_near.cpp
  linear/gamg.cpp
  solve/static_solve.cpp
  solve/prepared_system.cpp
  solve/rigid_blocks.cpp
  solve/strain_columns.cpp
  solve/active_set.cpp
  solve/tangent.cpp
  solve/verdict.cpp
  solve/probe_sets.cpp
  solve/report.cpp
  solve/accuracy.cpp
  tensor/tensor.cpp
  tensor/transverse_isotropy.cpp
  theory/pair_element.cpp
  theory/pair_system.cpp
  theory/pair_relaxation.cpp
  theory/estimate.cpp
  theory/mean_field.cpp
  theory/moment_closure.cpp
  theory/estimate_set.cpp
)
target_include_directories(stiff SYSTEM PRIVATE ${SUITESPARSE_INCLUDE_DIR} ${MUMPS_INCLUDE_DIR} ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(stiff PUBLIC dem Eigen3::Eigen nlohmann_json::nlohmann_json
                            PRIVATE ${SUITESPARSE_LIBRARIES} ${MUMPS_dmumps_LIBRARY} ${MUMPS_common_LIBRARY} ${HDF5_C_LIBRARIES})
target_compile_options(stiff PRIVATE -Wall -Wextra)
# PETSc (Debian petsc-dev, with MPI under it) for the gamg backend: optional, and only gamg.cpp sees
# its headers (the rest of libstiff uses sequential MUMPS, whose mpi.h stands in for MPI's).
pkg_check_modules(PETSC QUIET IMPORTED_TARGET PETSc)
pkg_check_modules(MPI_C QUIET IMPORTED_TARGET mpi-c)  # Debian's MPI (OpenMPI), as PETSc's own build
option(GRANSTIFF_PETSC "Build the gamg backend on PETSc when PETSc is installed" ON)
if(GRANSTIFF_PETSC AND PETSC_FOUND AND MPI_C_FOUND)
  set_property(SOURCE linear/gamg.cpp APPEND PROPERTY COMPILE_DEFINITIONS GRANSTIFF_HAVE_PETSC)
  set_property(SOURCE linear/gamg.cpp APPEND PROPERTY INCLUDE_DIRECTORIES ${PETSC_INCLUDE_DIRS} ${MPI_C_INCLUDE_DIRS})
  target_link_libraries(stiff PRIVATE PkgConfig::PETSC PkgConfig::MPI_C)
  set(GRANSTIFF_WITH_PETSC ON CACHE INTERNAL "libstiff links PETSc (the installed package finds it)")
  message(STATUS "granstiff: the gamg backend on PETSc ${PETSC_VERSION}")
else()
  set(GRANSTIFF_WITH_PETSC OFF CACHE INTERNAL "libstiff links PETSc (the installed package finds it)")
  message(STATUS "granstiff: no PETSc (or GRANSTIFF_PETSC=OFF): --solver gamg is not built")
endif()

# The interface (docs/design.md "Public and internal headers"); tests/layout checks that no public
# header includes an internal one.
set(stiff_public_headers
  network/network.hpp network/rattlers.hpp network/floppy.hpp network/plausibility.hpp
  assembly/assembly.hpp assembly/contact_jacobian.hpp assembly/dofs.hpp
  linear/solvers.hpp
  solve/static_solve.hpp solve/prepared_system.hpp solve/probe_sets.hpp solve/accuracy.hpp solve/report.hpp solve/stopwatch.hpp
  tensor/tensor.hpp tensor/transverse_isotropy.hpp tensor/voigt.hpp
  theory/pair_element.hpp theory/pair_system.hpp theory/pair_relaxation.hpp theory/estimate.hpp
  theory/mean_field.hpp theory/moment_closure.hpp theory/estimate_set.hpp)
set(stiff_internal_headers linear/cholmod_view.hpp linear/direct_backends.hpp solve/steps.hpp)
list(TRANSFORM stiff_public_headers PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
list(TRANSFORM stiff_internal_headers PREPEND ${CMAKE_CURRENT_SOURCE_DIR}/)
target_sources(stiff
  PUBLIC FILE_SET HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES ${stiff_public_headers}
  PRIVATE FILE_SET internal TYPE HEADERS BASE_DIRS ${PROJECT_SOURCE_DIR} FILES ${stiff_internal_headers})
# Eigen's IncompleteLUT returns its info() before any factorisation has set it (IterativeSolverBase
# reads it after analyzePattern): an uninitialised enum that UBSan's enum check reports. Not ours,
# and harmless (factorize sets it before it matters); the check stays on everywhere else.
if(GRANSTIFF_SANITIZE)
  set_source_files_properties(linear/iterative.cpp PROPERTIES COMPILE_OPTIONS "-fno-sanitize=enum")
endif()

# The installed package's name for it (granstiff::stiff); PIC for the Python module.
add_library(granstiff::stiff ALIAS stiff)
set_target_properties(stiff PROPERTIES EXPORT_NAME stiff OUTPUT_NAME granstiff_stiff POSITION_INDEPENDENT_CODE ON)
# PIC code that no one interposes: calls within the library stay direct and inlinable.
target_compile_options(stiff PRIVATE -fno-semantic-interposition)
install(TARGETS stiff EXPORT granstiffTargets
  ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
  FILE_SET HEADERS DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/granstiff)
