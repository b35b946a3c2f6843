# Checkpoint and history files: round trips, atomic writes, refusal of bad files, and an
# independent reader (h5py) checking the H5MD view.
granstiff_test(checkpoint_tests checkpoint_test.cpp history_test.cpp atomic_file_test.cpp)
# The tests edit files through the HDF5 C API (and libdem's internal h5_util) to corrupt them.
target_link_libraries(checkpoint_tests PRIVATE dem GTest::gmock ${HDF5_C_LIBRARIES})
target_include_directories(checkpoint_tests PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(checkpoint_tests PRIVATE
  GRANSTIFF_VERSION_FOR_TESTS="${PROJECT_VERSION}")

add_executable(write_sample_checkpoint write_sample_checkpoint.cpp)
target_link_libraries(write_sample_checkpoint PRIVATE dem)

set(sample_checkpoint ${CMAKE_CURRENT_BINARY_DIR}/sample_checkpoint.h5)
add_test(NAME checkpoint_write_sample COMMAND write_sample_checkpoint ${sample_checkpoint})
set_tests_properties(checkpoint_write_sample PROPERTIES FIXTURES_SETUP checkpoint_sample)
add_test(NAME checkpoint_h5py_read
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/h5py_read.py ${sample_checkpoint})
set_tests_properties(checkpoint_h5py_read PROPERTIES FIXTURES_REQUIRED checkpoint_sample)
