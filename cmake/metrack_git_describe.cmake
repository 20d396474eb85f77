# Run at build time (cmake -P, from io/CMakeLists.txt's metrack_git_describe
# target): writes OUTPUT, a header defining METRACK_GIT_DESCRIBE as
# `git describe --always --dirty` of SOURCE_DIR, or "" when SOURCE_DIR is not
# the top of a git checkout (a source tarball, or a copy inside another
# repository). The header is rewritten only when its content changes, so a
# rebuild without a new commit or a new edit recompiles nothing.
#   -DSOURCE_DIR=... -DOUTPUT=... [-DGIT_EXECUTABLE=...]
# "-dirty" is decided with `git status` under GIT_OPTIONAL_LOCKS=0 rather than
# `describe --dirty`, which refreshes and rewrites the index: the build never
# writes into .git. Both ignore untracked files.
set(describe "")
if(GIT_EXECUTABLE)
  set(ENV{GIT_OPTIONAL_LOCKS} 0)
  execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" rev-parse --show-toplevel
                  OUTPUT_VARIABLE top RESULT_VARIABLE rc
                  OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
  file(REAL_PATH "${SOURCE_DIR}" src)
  if(rc EQUAL 0 AND top)
    file(REAL_PATH "${top}" top)
  endif()
  if(rc EQUAL 0 AND top STREQUAL src)
    execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" describe --always
                    OUTPUT_VARIABLE describe RESULT_VARIABLE rc
                    OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
    if(NOT rc EQUAL 0)
      set(describe "")
    else()
      execute_process(COMMAND "${GIT_EXECUTABLE}" -C "${SOURCE_DIR}" status --porcelain
                              --untracked-files=no
                      OUTPUT_VARIABLE changes RESULT_VARIABLE rc ERROR_QUIET)
      if(rc EQUAL 0 AND NOT changes STREQUAL "")
        string(APPEND describe "-dirty")
      endif()
    endif()
  endif()
endif()
# Only what `git describe` can print ends up in a C string.
string(REGEX REPLACE "[^A-Za-z0-9._+-]" "" describe "${describe}")

set(content "// Generated at build time by cmake/metrack_git_describe.cmake; do not edit.
#define METRACK_GIT_DESCRIBE \"${describe}\"
")
set(old "")
if(EXISTS "${OUTPUT}")
  file(READ "${OUTPUT}" old)
endif()
if(NOT old STREQUAL content)
  file(WRITE "${OUTPUT}" "${content}")
endif()
