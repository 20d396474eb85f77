find_package(GTest REQUIRED)
find_package(benchmark REQUIRED)
include(GoogleTest)

# The Python that has h5py (session and CLI tests read sessions with it): Debian's python3-h5py lives in /usr/bin/python3,
# which a pyenv or venv python3 earlier on PATH does not see.
set(METRACK_H5PY_PYTHON "")
find_program(METRACK_PATH_PYTHON3 python3)
foreach(py /usr/bin/python3 ${METRACK_PATH_PYTHON3})
  if(NOT METRACK_H5PY_PYTHON AND EXISTS "${py}")
    execute_process(COMMAND "${py}" -c "import h5py" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
    if(rc EQUAL 0)
      set(METRACK_H5PY_PYTHON "${py}")
    endif()
  endif()
endforeach()

# One test program per source folder family; every TEST becomes a ctest entry.
function(metrack_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

metrack_add_test(metrack_core_tests
  SOURCES
    core/rig_test.cpp
    core/plausible_range_test.cpp
    core/dsp/peak_filter_test.cpp
    core/dsp/matched_filter_bank_test.cpp
    core/dsp/welch_test.cpp
    core/field_test.cpp
    core/pair_distance_test.cpp
    core/pose_test.cpp
    core/frame_time_test.cpp
    core/pipeline_test.cpp
    core/long_run_test.cpp
    core/sim/simulator_test.cpp
    core/review/envelope_pyramid_test.cpp
    core/review/frame_quality_test.cpp
    core/estimator/field_smoother_test.cpp
    core/estimator/live_precise_test.cpp
    core/estimator/spectral_wiener_test.cpp
  LIBS metrack_core)
# The range table's documentation, which plausible_range_test checks.
target_compile_definitions(metrack_core_tests PRIVATE
  METRACK_FORMATS_DOC="${PROJECT_SOURCE_DIR}/docs/user/formats/formats.md")

foreach(sub core/characterization core/calibration core/live core/gait)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()

if(NOT METRACK_CORE_ONLY)
  metrack_add_test(metrack_io_tests
    SOURCES
      io/rig_json_test.cpp
      io/json_reader_test.cpp
      io/audio_file_test.cpp
      io/reference_tsv_test.cpp
      io/distances_tsv_test.cpp
      io/calibration_json_test.cpp
      io/output_file_test.cpp
      io/input_file_test.cpp
      io/review/session_overview_test.cpp
      io/review/annotations_test.cpp
      io/jobs/process_job_test.cpp
      io/jobs/job_runner_test.cpp
      io/jobs/gait_job_test.cpp
    LIBS metrack_io)
  metrack_add_test(metrack_engine_tests
    SOURCES io/engine/engine_test.cpp io/acquisition/acquisition_test.cpp
      io/acquisition/bench_test.cpp
    LIBS metrack_io)
  # The bench through PortAudio and a private PulseAudio server (skips
  # without pulseaudio, as tests/io/device's loopback tests).
  metrack_add_test(metrack_bench_loopback_tests
    SOURCES io/acquisition/bench_loopback_test.cpp
    LIBS metrack_io)
  target_compile_definitions(metrack_bench_loopback_tests PRIVATE
    METRACK_PULSE_LOOPBACK_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/pulse_loopback.sh")
  add_subdirectory(io/session_h5)
  add_subdirectory(io/export)
  add_subdirectory(io/device)
  add_subdirectory(app)
  add_subdirectory(fuzz)
  if(METRACK_BUILD_GUI)
    add_subdirectory(ui)
  endif()
endif()

add_subdirectory(bench)
