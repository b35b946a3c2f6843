# The libraries' public headers include only public headers (docs/design.md "Public and internal
# headers").
add_test(NAME layout_public_headers
  COMMAND ${CMAKE_COMMAND} -DROOT=${PROJECT_SOURCE_DIR}
    "-DPUBLIC=$<JOIN:$<TARGET_PROPERTY:dem,HEADER_SET>,|>|$<JOIN:$<TARGET_PROPERTY:stiff,HEADER_SET>,|>"
    "-DINTERNAL=$<JOIN:$<TARGET_PROPERTY:dem,HEADER_SET_internal>,|>|$<JOIN:$<TARGET_PROPERTY:stiff,HEADER_SET_internal>,|>"
    -P ${CMAKE_CURRENT_SOURCE_DIR}/check_headers.cmake)
