# libstiff: Jacobians against libdem's force routine, lattices, metamorphic and hard cases.
add_library(stiff_test_support STATIC packings.cpp fd_harness.cpp)
target_link_libraries(stiff_test_support PUBLIC stiff dem)
target_compile_options(stiff_test_support PRIVATE -Wall -Wextra)

granstiff_test(stiff_jacobian_test jacobian_test.cpp)
target_link_libraries(stiff_jacobian_test PRIVATE stiff_test_support stiff dem)

granstiff_test(stiff_lattice_test lattices_test.cpp)
target_link_libraries(stiff_lattice_test PRIVATE stiff_test_support stiff dem)

granstiff_test(stiff_solve_test static_solve_test.cpp)
target_link_libraries(stiff_solve_test PRIVATE stiff_test_support stiff dem)

granstiff_test(stiff_metamorphic_test metamorphic_test.cpp)
target_link_libraries(stiff_metamorphic_test PRIVATE stiff_test_support stiff dem)

granstiff_test(stiff_hard_cases_test hard_cases_test.cpp)
target_link_libraries(stiff_hard_cases_test PRIVATE stiff_test_support stiff dem)

granstiff_test(stiff_tensor_test tensor_test.cpp)
target_link_libraries(stiff_tensor_test PRIVATE stiff)

granstiff_test(stiff_checkpoint_test checkpoint_network_test.cpp)
target_link_libraries(stiff_checkpoint_test PRIVATE stiff_test_support stiff dem)

# Packings made by libdem's engine in the test (isotropic, near-isostatic, at the Coulomb cap).
granstiff_test(stiff_libdem_packings_test libdem_packings_test.cpp)
target_link_libraries(stiff_libdem_packings_test PRIVATE stiff_test_support stiff dem)

# Local floppy modes of particles held by two contacts and of sliding contacts.
granstiff_test(stiff_local_modes_test local_modes_test.cpp)
target_link_libraries(stiff_local_modes_test PRIVATE stiff_test_support stiff dem)

# DEM probes (libdem/protocol/probe.hpp) against the static solve and closed forms.
granstiff_test(stiff_probe_test probe_vs_solve_test.cpp)
target_link_libraries(stiff_probe_test PRIVATE stiff_test_support stiff dem)
# The iterative backends against the direct ones.
granstiff_test(stiff_iterative_test iterative_test.cpp)
target_link_libraries(stiff_iterative_test PRIVATE stiff_test_support stiff dem)
# GMRES on nearby factors, several systems in lockstep (the consistent sliding solve's re-solves).
granstiff_test(stiff_gmres_near_test gmres_near_test.cpp)
target_link_libraries(stiff_gmres_near_test PRIVATE stiff)
# The pair theories (libstiff/theory) against the static solve, the assembly and their closed forms.
granstiff_test(stiff_theory_test theory_test.cpp)
target_link_libraries(stiff_theory_test PRIVATE stiff_test_support stiff dem)
