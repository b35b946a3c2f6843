# `import granstiff` (pybind11): built for Debian's /usr/bin/python3 unless Python3_EXECUTABLE names
# another interpreter; installed under lib/python3/dist-packages (Debian's layout for modules
# outside the interpreter's own tree).
if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
  set(Python3_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the granstiff module is built for")
endif()
find_package(Python3 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)
# One translation unit against static archives: link-time optimisation would only slow the link.
set(CMAKE_INTERPROCEDURAL_OPTIMIZATION OFF)
pybind11_add_module(granstiff_python MODULE granstiff_module.cpp)
target_link_libraries(granstiff_python PRIVATE stiff)
target_compile_options(granstiff_python PRIVATE -Wall -Wextra)
target_compile_definitions(granstiff_python PRIVATE GRANSTIFF_VERSION="${PROJECT_VERSION}")
set_target_properties(granstiff_python PROPERTIES OUTPUT_NAME granstiff
                      LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
# Not CMAKE_INSTALL_LIBDIR: for the prefix /usr that is Debian's multiarch lib/x86_64-linux-gnu,
# while Debian's python3 looks in /usr/lib/python3/dist-packages.
set(GRANSTIFF_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING
    "Where `cmake --install` puts the granstiff Python module (relative to the prefix)")
install(TARGETS granstiff_python LIBRARY DESTINATION ${GRANSTIFF_PYTHON_INSTALL_DIR})
