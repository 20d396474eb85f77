# io/session_h5 tests: round trip, other readers (h5dump, h5py), refusal to
# overwrite, damaged files, kill -9, disk full, flush cadence; the same for the
# characterization session.
find_package(HDF5 REQUIRED COMPONENTS C)
find_program(METRACK_H5DUMP h5dump)
find_program(METRACK_H5CLEAR h5clear)

# Helper process: the writer the kill test SIGKILLs, and an SWMR reader.
add_executable(metrack_session_test_helper session_test_helper.cpp)
target_link_libraries(metrack_session_test_helper PRIVATE metrack_session_h5)
target_include_directories(metrack_session_test_helper PRIVATE ${PROJECT_SOURCE_DIR})

metrack_add_test(metrack_session_tests
  SOURCES
    session_roundtrip_test.cpp
    session_tools_test.cpp
    session_damage_test.cpp
    session_crash_test.cpp
    session_disk_full_test.cpp
    characterization_session_test.cpp
  LIBS metrack_session_h5
  ALSO slow "^SessionDamage\\.EveryBitFlipInTheFirst4KbIsOpenedOrRefusedByName$")
# The damage tests make a foreign HDF5 file with the C API.
target_include_directories(metrack_session_tests PRIVATE ${HDF5_INCLUDE_DIRS})
target_link_libraries(metrack_session_tests PRIVATE ${HDF5_C_LIBRARIES})
target_compile_definitions(metrack_session_tests PRIVATE
  METRACK_SESSION_HELPER="$<TARGET_FILE:metrack_session_test_helper>"
  METRACK_H5DUMP="${METRACK_H5DUMP}"
  METRACK_H5CLEAR="${METRACK_H5CLEAR}"
  METRACK_H5PY_PYTHON="${METRACK_H5PY_PYTHON}")
add_dependencies(metrack_session_tests metrack_session_test_helper)
