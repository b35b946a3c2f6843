granstiff_test(dem_tests
  contact_law_test.cpp
  neighbours_test.cpp
  stress_test.cpp
  engine_test.cpp
  scene_test.cpp
  restart_test.cpp
  triaxial_test.cpp
  team_test.cpp
)
target_link_libraries(dem_tests PRIVATE dem)
target_include_directories(dem_tests PRIVATE ${PROJECT_SOURCE_DIR})
