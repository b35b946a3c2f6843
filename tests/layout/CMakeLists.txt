# Every relative link of the Markdown pages resolves; every option docs/cli.md names is in --help.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout_docs_links_and_options
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR} $<TARGET_FILE:granstiff>)
