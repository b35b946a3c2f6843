cmake_minimum_required(VERSION 3.25)
project(granstiff VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
# -O3 without -ffast-math: bit-exact restarts and thread-count independence need IEEE arithmetic.
set(CMAKE_CXX_FLAGS_RELEASE "-O3 -DNDEBUG -march=x86-64-v2")
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
option(GRANSTIFF_BENCH "Build the benchmarks (bench/)" ON)
# The test suite's second pass (scripts/test): every report of AddressSanitizer or
# UndefinedBehaviorSanitizer, float-to-int overflow included, ends the process with an error.
option(GRANSTIFF_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
if(GRANSTIFF_SANITIZE)
  add_compile_options(-fsanitize=address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
# The Python module; not in the sanitizer build, whose instrumented code an uninstrumented python
# cannot load (the libraries it wraps are tested there through the C++ suites).
if(GRANSTIFF_SANITIZE OR GRANSTIFF_FUZZ)
  option(GRANSTIFF_PYTHON "Build the Python module granstiff (python/)" OFF)
else()
  option(GRANSTIFF_PYTHON "Build the Python module granstiff (python/)" ON)
endif()
# Fuzzing (fuzz/, run by fuzz/run): every library instrumented for libFuzzer's coverage and built
# with the sanitizers, so a finding is a report, not a silent corruption. Needs clang.
option(GRANSTIFF_FUZZ "Build the libFuzzer targets in fuzz/ (clang)" OFF)
if(GRANSTIFF_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "GRANSTIFF_FUZZ needs clang (-DCMAKE_CXX_COMPILER=clang++ -DCMAKE_C_COMPILER=clang)")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined,float-cast-overflow -fno-sanitize-recover=all
                      -fno-omit-frame-pointer -g)
  add_link_options(-fsanitize=address,undefined,float-cast-overflow)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
include(GNUInstallDirs)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(ZLIB REQUIRED)  # CRC-32 of the restart layer (HDF5 depends on zlib already)
find_package(OpenMP REQUIRED COMPONENTS CXX)
find_package(PkgConfig REQUIRED)
pkg_check_modules(TOMLPP REQUIRED IMPORTED_TARGET tomlplusplus)
find_package(CLI11 CONFIG REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

# Provenance baked into every checkpoint and into --version: the commit, read at every build
# (generated/granstiff_git_hash.hpp, rewritten only when it changes).
set(GRANSTIFF_GENERATED_DIR ${CMAKE_BINARY_DIR}/generated)
add_custom_target(git_hash
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${CMAKE_SOURCE_DIR} -DOUT=${GRANSTIFF_GENERATED_DIR}/granstiff_git_hash.hpp
          -P ${CMAKE_SOURCE_DIR}/scripts/git_hash.cmake
  BYPRODUCTS ${GRANSTIFF_GENERATED_DIR}/granstiff_git_hash.hpp
  COMMENT "Reading the source tree's commit")

add_subdirectory(libdem)
add_subdirectory(libstiff)
add_subdirectory(apps)
include(cmake/granstiff_install.cmake)
if(GRANSTIFF_PYTHON)
  add_subdirectory(python)
endif()

include(CTest)
if(BUILD_TESTING)
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(GRANSTIFF_BENCH)
  add_subdirectory(bench)
endif()
if(GRANSTIFF_FUZZ)
  add_subdirectory(fuzz)
endif()
