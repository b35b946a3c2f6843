# `cmake --install` into a scratch prefix; a consumer project configured, built and run against it
# (check_install.py). It needs every installed target built: run after the build, as ctest is.
set(install_linker_flags "")
if(GRANSTIFF_SANITIZE)
  set(install_linker_flags "-fsanitize=address,undefined,float-cast-overflow")
endif()
if(GRANSTIFF_PYTHON)
  set(install_python 1)
else()
  set(install_python 0)
endif()
add_test(NAME install_consumer
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/check_install.py ${CMAKE_COMMAND} ${PROJECT_BINARY_DIR}
                 ${CMAKE_CURRENT_SOURCE_DIR}/consumer ${PROJECT_BINARY_DIR}/test-scratch/install
                 ${PROJECT_BINARY_DIR}/test-scratch/cli-tiny/isotropic.h5 ${CMAKE_CXX_COMPILER} ${CMAKE_INSTALL_LIBDIR} ${install_python}
                 "${install_linker_flags}")
set_tests_properties(install_consumer PROPERTIES FIXTURES_REQUIRED cli_tiny TIMEOUT 900)
