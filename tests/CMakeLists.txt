# One GoogleTest executable per area; each area's CMakeLists lists its own files.
include(GoogleTest)
function(granstiff_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE GRANSTIFF_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
                                             GRANSTIFF_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endfunction()
add_subdirectory(dem)
add_subdirectory(checkpoint)
add_subdirectory(stiff)
add_subdirectory(cli)
add_subdirectory(layout)
