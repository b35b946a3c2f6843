# The Python module under /usr/bin/python3: the CLI's answers on the tiny checkpoints, an FCC
# lattice from NumPy arrays against its closed form, bad input as exceptions with their messages.
set(python_env ${CMAKE_COMMAND} -E env PYTHONPATH=${PROJECT_BINARY_DIR}/python OMP_NUM_THREADS=1)
set(scratch ${PROJECT_BINARY_DIR}/test-scratch)
add_test(NAME python_matches_cli
         COMMAND ${python_env} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_matches_cli.py
                 $<TARGET_FILE:granstiff> ${scratch}/cli-tiny/isotropic.h5 ${scratch}/cli-tiny-triaxial/star-1.h5)
set_tests_properties(python_matches_cli PROPERTIES FIXTURES_REQUIRED "cli_tiny;cli_tiny_triaxial" TIMEOUT 300)
add_test(NAME python_fcc_lattice
         COMMAND ${python_env} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_fcc_lattice.py)
add_test(NAME python_errors
         COMMAND ${python_env} /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_errors.py
                 $<TARGET_FILE:granstiff> ${CMAKE_CURRENT_SOURCE_DIR}/check_errors.py)
