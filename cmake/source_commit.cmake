# Writes OUT, a header defining EXCOV_SOURCE_COMMIT: `git describe` of SRC
# ("unknown" outside a git clone), run at build time so that a report names
# the commit it was built from. The file is rewritten only when it changes.
execute_process(COMMAND git -C "${SRC}" describe --always --dirty --abbrev=12 OUTPUT_VARIABLE commit
                OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET RESULT_VARIABLE rc)
if(NOT rc EQUAL 0 OR commit STREQUAL "")
  set(commit "unknown")
endif()
set(text "// Generated at build time by cmake/source_commit.cmake: do not edit.\n#pragma once\n#define EXCOV_SOURCE_COMMIT \"${commit}\"\n")
if(EXISTS "${OUT}")
  file(READ "${OUT}" old)
  if(old STREQUAL text)
    return()
  endif()
endif()
file(WRITE "${OUT}" "${text}")
