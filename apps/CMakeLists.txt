add_executable(granstiff
  granstiff.cpp
  cmd_simulate.cpp
  cmd_inspect.cpp
  cmd_solve.cpp
  cmd_plot.cpp
  cmd_probe.cpp
  cmd_pipeline.cpp
  cmd_import.cpp
  cmd_export.cpp
  pipeline_cases.cpp
  pipeline_accuracy.cpp
  pipeline_results.cpp
  pipeline_verdicts.cpp
  tensor_summary.cpp
  progress.cpp
  python_script.cpp
  nearest_name.cpp
)
target_link_libraries(granstiff PRIVATE stiff dem CLI11::CLI11 nlohmann_json::nlohmann_json PkgConfig::TOMLPP)
target_compile_options(granstiff PRIVATE -Wall -Wextra)
target_include_directories(granstiff PRIVATE ${PROJECT_SOURCE_DIR})
target_include_directories(granstiff SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_link_libraries(granstiff PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(granstiff PRIVATE GRANSTIFF_VERSION="${PROJECT_VERSION}")
target_include_directories(granstiff PRIVATE ${GRANSTIFF_GENERATED_DIR})
add_dependencies(granstiff git_hash)
# The figure script of `granstiff plot`, next to the binary (configure_file re-copies it on change).
configure_file(python/plot_run.py ${CMAKE_BINARY_DIR}/bin/granstiff_plot_run.py COPYONLY)
configure_file(python/pipeline_report.py ${CMAKE_BINARY_DIR}/bin/granstiff_pipeline_report.py COPYONLY)
configure_file(python/figure_style.py ${CMAKE_BINARY_DIR}/bin/granstiff_figure_style.py COPYONLY)
configure_file(python/yade_export.py ${CMAKE_BINARY_DIR}/bin/granstiff_yade_export.py COPYONLY)

# The scenes `granstiff pipeline` runs without a SCENE argument, embedded in the binary (re-read
# whenever a scene file changes: CMAKE_CONFIGURE_DEPENDS).
set(scene_dir ${PROJECT_SOURCE_DIR}/data/scenes)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${scene_dir}/reference.toml ${scene_dir}/quick.toml)
file(READ ${scene_dir}/reference.toml GRANSTIFF_REFERENCE_SCENE)
file(READ ${scene_dir}/quick.toml GRANSTIFF_QUICK_SCENE)
configure_file(embedded_scenes.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/apps/embedded_scenes.hpp @ONLY)
target_include_directories(granstiff PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
