# Fuzz targets of the file readers (tests/fuzz/README.md).
#
# Always: fuzz_replay_<name>, the target's LLVMFuzzerTestOneInput behind a
# plain main() (replay_main.cpp) that runs the seed corpus and the saved
# regression inputs once; ctest runs it as Fuzz.<name>.CorpusAndRegressions.
# pending/ (findings not fixed yet) is not replayed.
#
# With clang and -DMETRACK_FUZZERS=ON (packaging/fuzz.sh): fuzz_<name>, real
# libFuzzer binaries. The libraries they link need the sanitizers and the
# coverage instrumentation too, so fuzz.sh configures the whole build with
# -fsanitize=address,undefined,fuzzer-no-link; the targets add libFuzzer.
option(METRACK_FUZZERS "Build the libFuzzer binaries fuzz_<name> (clang only)" OFF)
if(METRACK_FUZZERS AND NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "METRACK_FUZZERS needs clang (libFuzzer); "
                      "CMAKE_CXX_COMPILER is ${CMAKE_CXX_COMPILER_ID}")
endif()

find_package(HDF5 REQUIRED COMPONENTS C)

set(METRACK_FUZZ_TARGETS rig calibration reference distances audio session
    characterization_session calibration_set session_exports annotations
    lsl_query lsl_stream_info lsl_feed_headers lsl_samples lsl_timedata lsl_rigid_body)

foreach(name IN LISTS METRACK_FUZZ_TARGETS)
  set(libs metrack_io)
  if(name STREQUAL "session" OR name STREQUAL "characterization_session" OR
     name STREQUAL "calibration_set")
    set(libs metrack_session_h5 ${HDF5_C_LIBRARIES})
  elseif(name MATCHES "^lsl_")
    set(libs metrack_lsl)  # the parsers of LSL network input (io/lsl)
  endif()

  add_executable(fuzz_replay_${name} fuzz_${name}.cpp replay_main.cpp)
  target_include_directories(fuzz_replay_${name} PRIVATE ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
  target_link_libraries(fuzz_replay_${name} PRIVATE ${libs})
  # session_exports reads sessions: the session seeds are its seeds too.
  set(extra_corpus)
  if(name STREQUAL "session_exports")
    set(extra_corpus ${CMAKE_CURRENT_SOURCE_DIR}/corpus/session)
  endif()
  add_test(NAME Fuzz.${name}.CorpusAndRegressions
           COMMAND fuzz_replay_${name} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${name} ${extra_corpus}
                   ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${name})
  set_tests_properties(Fuzz.${name}.CorpusAndRegressions PROPERTIES TIMEOUT 120 LABELS fuzz)

  if(METRACK_FUZZERS)
    add_executable(fuzz_${name} fuzz_${name}.cpp)
    target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR} ${HDF5_INCLUDE_DIRS})
    target_link_libraries(fuzz_${name} PRIVATE ${libs})
    target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
    target_compile_definitions(fuzz_${name} PRIVATE METRACK_LIBFUZZER)
    target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  endif()
endforeach()

# The seed writer of fuzz_characterization_session (tests/fuzz/make_seeds.sh).
add_executable(fuzz_seed_characterization_session seed_characterization_session.cpp)
target_link_libraries(fuzz_seed_characterization_session PRIVATE metrack_session_h5)

# The structure-aware JSON mutator (json_mutator.h) and the readers' contract
# on its documents, in every ctest run.
metrack_add_test(metrack_fuzz_mutator_tests SOURCES json_mutator_test.cpp LIBS metrack_io LABEL fuzz)
target_compile_definitions(metrack_fuzz_mutator_tests PRIVATE
  METRACK_FUZZ_CORPUS="${CMAKE_CURRENT_SOURCE_DIR}/corpus")
