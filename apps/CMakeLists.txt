add_executable(granstiff
  granstiff.cpp
  cmd_simulate.cpp
  cmd_inspect.cpp
  cmd_solve.cpp
  cmd_plot.cpp
  cmd_probe.cpp
  tensor_summary.cpp
  progress.cpp
)
target_link_libraries(granstiff PRIVATE stiff dem CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_options(granstiff PRIVATE -Wall -Wextra)
target_include_directories(granstiff PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(granstiff PRIVATE GRANSTIFF_VERSION_STRING="${PROJECT_VERSION}+${GRANSTIFF_GIT_HASH}")
# The figure script of `granstiff plot`, next to the binary (configure_file re-copies it on change).
configure_file(python/plot_run.py ${CMAKE_BINARY_DIR}/bin/granstiff_plot_run.py COPYONLY)
