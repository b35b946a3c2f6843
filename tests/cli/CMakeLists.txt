# End-to-end tests of the command line: a tiny scene simulated, inspected, and bad input refused.
set(tiny_out ${PROJECT_BINARY_DIR}/test-scratch/cli-tiny)
add_test(NAME cli_simulate_tiny
         COMMAND ${CMAKE_COMMAND} -E env OMP_NUM_THREADS=1
                 $<TARGET_FILE:granstiff> simulate ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml --out ${tiny_out})
set_tests_properties(cli_simulate_tiny PROPERTIES FIXTURES_SETUP cli_tiny TIMEOUT 300)

add_test(NAME cli_inspect_json
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_inspect_json.py
                 $<TARGET_FILE:granstiff> ${tiny_out}/isotropic.h5)
set_tests_properties(cli_inspect_json PROPERTIES FIXTURES_REQUIRED cli_tiny)

# Bad input: a clear one-line error naming the file, and a non-zero exit, never a crash.
add_test(NAME cli_inspect_missing_file COMMAND $<TARGET_FILE:granstiff> inspect /nonexistent/x.h5)
set_tests_properties(cli_inspect_missing_file PROPERTIES WILL_FAIL TRUE)
add_test(NAME cli_inspect_not_hdf5 COMMAND $<TARGET_FILE:granstiff> inspect ${CMAKE_CURRENT_SOURCE_DIR}/tiny.toml)
set_tests_properties(cli_inspect_not_hdf5 PROPERTIES
  PASS_REGULAR_EXPRESSION "granstiff: error: checkpoint .*tiny.toml")
add_test(NAME cli_simulate_bad_scene COMMAND $<TARGET_FILE:granstiff> simulate ${CMAKE_CURRENT_SOURCE_DIR}/check_inspect_json.py --out ${PROJECT_BINARY_DIR}/test-scratch/cli-bad)
set_tests_properties(cli_simulate_bad_scene PROPERTIES
  PASS_REGULAR_EXPRESSION "granstiff: error: scene .*check_inspect_json.py:[0-9]+")
add_test(NAME cli_help COMMAND $<TARGET_FILE:granstiff> --help)
set_tests_properties(cli_help PROPERTIES PASS_REGULAR_EXPRESSION "simulate.*inspect")

# granstiff solve with an iterative backend on the tiny scene's packing: the JSON names it.
add_test(NAME cli_solve_iterative
         COMMAND $<TARGET_FILE:granstiff> solve ${tiny_out}/isotropic.h5 --geometric off --solver iterative
                 --tolerance 1e-6 --json)
set_tests_properties(cli_solve_iterative PROPERTIES FIXTURES_REQUIRED cli_tiny
  PASS_REGULAR_EXPRESSION "\"backend\": \"cg\".*\"converged\": true")
add_test(NAME cli_solve_cg_refuses_nonsymmetric
         COMMAND $<TARGET_FILE:granstiff> solve ${tiny_out}/isotropic.h5 --solver cg)
set_tests_properties(cli_solve_cg_refuses_nonsymmetric PROPERTIES FIXTURES_REQUIRED cli_tiny
  PASS_REGULAR_EXPRESSION "granstiff: error: .*cg needs a symmetric K")
