# The libraries' public headers include only public headers (docs/design.md "Public and internal
# headers").
add_test(NAME layout_public_headers
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
    "-DPUBLIC=$<JOIN:$<TARGET_PROPERTY:dem,HEADER_SET>,|>|$<JOIN:$<TARGET_PROPERTY:stiff,HEADER_SET>,|>"
    "-DINTERNAL=$<JOIN:$<TARGET_PROPERTY:dem,HEADER_SET_internal>,|>|$<JOIN:$<TARGET_PROPERTY:stiff,HEADER_SET_internal>,|>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_headers.cmake)
# Every relative link of the Markdown pages resolves; every option docs/cli.md names is in --help.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME layout_docs_links_and_options
  COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/check_docs.py ${PROJECT_SOURCE_DIR} $<TARGET_FILE:granstiff>)
