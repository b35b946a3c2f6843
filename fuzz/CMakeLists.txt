# libFuzzer targets (-DGRANSTIFF_FUZZ=ON, clang only; the top-level CMakeLists instruments every
# library for coverage and builds it with ASan + UBSan): the checkpoint reader and the scene parser.
# fuzz/run builds the seed corpus and runs each target for a fixed number of inputs.
foreach(target checkpoint_reader scene_parser)
  add_executable(fuzz_${target} ${target}.cpp)
  target_link_libraries(fuzz_${target} PRIVATE dem)
  target_include_directories(fuzz_${target} PRIVATE ${PROJECT_SOURCE_DIR})
  target_link_options(fuzz_${target} PRIVATE -fsanitize=fuzzer)
endforeach()
add_executable(fuzz_write_seeds write_seeds.cpp)
target_link_libraries(fuzz_write_seeds PRIVATE dem)
target_include_directories(fuzz_write_seeds PRIVATE ${PROJECT_SOURCE_DIR})
