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
  network.cpp
  network_checkpoint.cpp
  contact_jacobian.cpp
  assembly.cpp
  rattlers.cpp
  floppy.cpp
  solvers.cpp
  mumps_factor.cpp
  iterative.cpp
  gmres_near.cpp
  tensor.cpp
  transverse_isotropy.cpp
  static_solve.cpp
  probe_sets.cpp
  report.cpp
  accuracy.cpp
)
target_include_directories(stiff SYSTEM PRIVATE ${SUITESPARSE_INCLUDE_DIR} ${MUMPS_INCLUDE_DIR} ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(stiff PUBLIC dem Eigen3::Eigen nlohmann_json::nlohmann_json
                            PRIVATE ${SUITESPARSE_LIBRARIES} ${MUMPS_dmumps_LIBRARY} ${MUMPS_common_LIBRARY} ${HDF5_C_LIBRARIES})
target_compile_options(stiff PRIVATE -Wall -Wextra)
