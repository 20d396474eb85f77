# ctest Version.*: runs PROGRAM ARGS (a ;-list) without a display and checks
# that it exits 0 and its output matches EXPECT (a regular expression).
#   cmake -DPROGRAM=... -DARGS=--version -DEXPECT=... -P check_version.cmake
unset(ENV{DISPLAY})
unset(ENV{WAYLAND_DISPLAY})
unset(ENV{QT_QPA_PLATFORM})
execute_process(COMMAND ${PROGRAM} ${ARGS} RESULT_VARIABLE rc OUTPUT_VARIABLE out
                ERROR_VARIABLE err TIMEOUT 30)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "${PROGRAM} ${ARGS}: exit ${rc}\n${out}${err}")
endif()
if(NOT out MATCHES "${EXPECT}")
  message(FATAL_ERROR "${PROGRAM} ${ARGS} printed\n${out}\nnot matching\n${EXPECT}")
endif()
message(STATUS "${out}")
