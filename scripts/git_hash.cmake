# Run at every build (add_custom_target git_hash in CMakeLists.txt): writes OUT, a header with the
# source tree's commit (12 hex digits, "+dirty" when tracked files differ from it, "unknown"
# outside git), only when that changed, so an unchanged tree rebuilds nothing. A hash taken once
# at configure time went stale on every later commit built in the same build directory.
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${SOURCE_DIR}
                OUTPUT_VARIABLE hash OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE failed)
if(failed OR NOT hash)
  set(hash "unknown")
else()
  execute_process(COMMAND git diff --quiet HEAD -- WORKING_DIRECTORY ${SOURCE_DIR} RESULT_VARIABLE dirty ERROR_QUIET)
  if(dirty)
    set(hash "${hash}+dirty")
  endif()
endif()
set(text "#pragma once\n// Generated at build time by scripts/git_hash.cmake.\n#define GRANSTIFF_GIT_HASH \"${hash}\"\n")
if(EXISTS ${OUT})
  file(READ ${OUT} old)
endif()
if(NOT "${old}" STREQUAL "${text}")
  file(WRITE ${OUT} "${text}")
endif()
