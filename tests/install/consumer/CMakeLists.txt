# A project outside the tree that uses the installed granstiff package (find_package).
cmake_minimum_required(VERSION 3.25)
project(granstiff_consumer LANGUAGES CXX)
find_package(granstiff 0.1 REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE granstiff::stiff)
