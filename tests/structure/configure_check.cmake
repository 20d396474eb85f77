# Configures the project afresh in BUILD_DIR (removed first and after a pass)
# and optionally builds one target, as a user's first build would:
#   cmake -DSOURCE_DIR=... -DBUILD_DIR=... -DGENERATOR=... [-DARGS=a|b]
#         [-DTARGET=t] [-DEXPECT_FILES=f;g] [-DFORBID=regex] -P configure_check.cmake
# FORBID: a regex the configure output must not match (e.g. a package looked for).
# EXPECT_FILES: paths relative to BUILD_DIR that must exist afterwards.
foreach(v SOURCE_DIR BUILD_DIR GENERATOR)
  if(NOT DEFINED ${v})
    message(FATAL_ERROR "configure_check: -D${v}= missing")
  endif()
endforeach()
file(REMOVE_RECURSE "${BUILD_DIR}")
string(REPLACE "|" ";" ARGS "${ARGS}")
execute_process(COMMAND ${CMAKE_COMMAND} -S "${SOURCE_DIR}" -B "${BUILD_DIR}" -G "${GENERATOR}" ${ARGS}
                OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "configure (${GENERATOR} ${ARGS}) failed (${rc}):\n${out}\n${err}")
endif()
if(DEFINED FORBID AND "${out}${err}" MATCHES "${FORBID}")
  message(FATAL_ERROR "configure (${ARGS}) output matches ${FORBID} (\"${CMAKE_MATCH_0}\"):\n${out}\n${err}")
endif()
if(DEFINED TARGET)
  execute_process(COMMAND ${CMAKE_COMMAND} --build "${BUILD_DIR}" --target "${TARGET}"
                  OUTPUT_VARIABLE out ERROR_VARIABLE err RESULT_VARIABLE rc)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "build of ${TARGET} (${GENERATOR}) failed (${rc}):\n${out}\n${err}")
  endif()
endif()
foreach(f IN LISTS EXPECT_FILES)
  if(NOT EXISTS "${BUILD_DIR}/${f}")
    message(FATAL_ERROR "${BUILD_DIR}/${f} missing after the build of ${TARGET} (${GENERATOR})")
  endif()
endforeach()
file(REMOVE_RECURSE "${BUILD_DIR}")
message(STATUS "configure_check: ${GENERATOR} ${ARGS} ${TARGET}: ok")
