# Benchmarks: programs that print figures and ratios against a baseline measured in the same run.
add_executable(bench_dem_throughput dem_throughput.cpp)
target_link_libraries(bench_dem_throughput PRIVATE dem CLI11::CLI11)
target_compile_options(bench_dem_throughput PRIVATE -Wall -Wextra)
# The quick scene (packing built when no checkpoint is given) and the LAMMPS inputs in bench/lammps/.
target_compile_definitions(bench_dem_throughput PRIVATE GRANSTIFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_executable(bench_stiff_phases stiff_phases.cpp)
target_link_libraries(bench_stiff_phases PRIVATE stiff dem)
# The static solve against bare CHOLMOD / UMFPACK calls on the same matrix (SuiteSparse headers and libraries).
target_include_directories(bench_stiff_phases SYSTEM PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_link_libraries(bench_stiff_phases PRIVATE ${SUITESPARSE_cholmod_LIBRARY} ${SUITESPARSE_umfpack_LIBRARY}
                                                 ${SUITESPARSE_suitesparseconfig_LIBRARY})
target_compile_options(bench_stiff_phases PRIVATE -Wall -Wextra)
add_executable(bench_stiff_scaling stiff_scaling.cpp)
target_link_libraries(bench_stiff_scaling PRIVATE stiff dem ${SUITESPARSE_cholmod_LIBRARY} ${SUITESPARSE_suitesparseconfig_LIBRARY})
target_include_directories(bench_stiff_scaling SYSTEM PRIVATE ${SUITESPARSE_INCLUDE_DIR})
target_compile_options(bench_stiff_scaling PRIVATE -Wall -Wextra)
add_executable(bench_probe_accuracy probe_accuracy.cpp)
target_link_libraries(bench_probe_accuracy PRIVATE stiff dem CLI11::CLI11)
target_compile_options(bench_probe_accuracy PRIVATE -Wall -Wextra)
# Accuracy against time: affine, direct, iterative at each tolerance (libstiff/solve/accuracy.hpp).
add_executable(bench_stiff_accuracy stiff_accuracy.cpp)
target_link_libraries(bench_stiff_accuracy PRIVATE stiff dem)
target_compile_options(bench_stiff_accuracy PRIVATE -Wall -Wextra)
# The consistent sliding solve: GMRES re-solves on the previous factors vs a factorisation per re-solve.
add_executable(bench_active_set active_set.cpp)
target_link_libraries(bench_active_set PRIVATE stiff dem CLI11::CLI11)
target_compile_options(bench_active_set PRIVATE -Wall -Wextra)
# LAMMPS's velocity-driven strain probes vs ours vs the direct static solve on one frictionless packing (issue 5).
add_executable(bench_probe_vs_lammps probe_vs_lammps.cpp)
target_link_libraries(bench_probe_vs_lammps PRIVATE stiff dem CLI11::CLI11)
target_compile_options(bench_probe_vs_lammps PRIVATE -Wall -Wextra)
target_compile_definitions(bench_probe_vs_lammps PRIVATE GRANSTIFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Trace of the force routine's output over a run, and the comparison of two traces (kernel changes).
add_executable(bench_dem_kernel_trace dem_kernel_trace.cpp)
target_link_libraries(bench_dem_kernel_trace PRIVATE dem CLI11::CLI11)
target_compile_options(bench_dem_kernel_trace PRIVATE -Wall -Wextra)
# The pair theories (libstiff/theory) against the direct static solve: time, error, symmetry diagnostics.
add_executable(bench_theory_estimates theory_estimates.cpp)
target_link_libraries(bench_theory_estimates PRIVATE stiff dem)
target_compile_options(bench_theory_estimates PRIVATE -Wall -Wextra)

# The gamg backend (PETSc multigrid) against the direct solve: time and error of A per tolerance.
add_executable(bench_stiff_gamg stiff_gamg.cpp)
target_link_libraries(bench_stiff_gamg PRIVATE stiff dem)
target_compile_options(bench_stiff_gamg PRIVATE -Wall -Wextra)
