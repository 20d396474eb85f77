find_package(GTest REQUIRED)
# Google Benchmark: the benchmarks (tests/bench); a core-only build goes without.
if(METRACK_CORE_ONLY)
  find_package(benchmark QUIET)
else()
  find_package(benchmark REQUIRED)
endif()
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

# ctest labels (docs/dev/building.md): every test has one of
#   unit      the rest: in-process tests of core, io and the tools
#   cli       runs the metrack executable
#   gui       Qt widget tests (QT_QPA_PLATFORM=offscreen)
#   loopback  PortAudio through a private PulseAudio server
#   fuzz      corpus and regression replays of the fuzz targets
#   packaging configures or builds the project itself
# and, over ~20 s on 2 cores, also `slow`. Labels.EveryTestHasOne
# (tests/structure/check_labels.py) fails on a test without one of the six.
#
# One test program per source folder family; every TEST becomes a ctest entry
# labelled LABEL (default unit). ALSO <label> <regex> ...: the tests whose ctest
# name matches <regex> get <label> as well (e.g. ALSO slow "^Suite\.Long").
function(metrack_add_test name)
  cmake_parse_arguments(T "" "LABEL" "SOURCES;LIBS;ALSO" ${ARGN})
  if(NOT T_LABEL)
    set(T_LABEL unit)
  endif()
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES LABELS "${T_LABEL}")
  if(T_ALSO)
    # The tests are known only at build time: ctest reads this script after
    # the discovered list (<target>_TESTS, GoogleTest module) and adds labels.
    set(script "foreach(t IN LISTS ${name}_TESTS)\n  set(labels ${T_LABEL})\n")
    while(T_ALSO)
      list(POP_FRONT T_ALSO label regex)
      string(APPEND script "  if(t MATCHES [=[${regex}]=])\n    list(APPEND labels ${label})\n  endif()\n")
    endwhile()
    string(APPEND script "  list(REMOVE_DUPLICATES labels)\n  set_tests_properties(\"\${t}\" PROPERTIES LABELS \"\${labels}\")\nendforeach()\n")
    file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake "${script}")
    set_property(DIRECTORY APPEND PROPERTY TEST_INCLUDE_FILES ${CMAKE_CURRENT_BINARY_DIR}/${name}_labels.cmake)
  endif()
endfunction()

# The include graph of app/ ui/ io/ core/ (docs/dev/layers.md) and the
# checker's own cases; every test labelled.
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  set(include_graph ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_include_graph.py)
  add_test(NAME IncludeGraph.Layers COMMAND ${Python3_EXECUTABLE} ${include_graph} ${PROJECT_SOURCE_DIR})
  add_test(NAME IncludeGraph.SelfTest COMMAND ${Python3_EXECUTABLE} ${include_graph} --self-test)
  # Every test of this build folder carries a category label.
  add_test(NAME Labels.EveryTestHasOne
    COMMAND ${Python3_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/structure/check_labels.py
            ${CMAKE_CTEST_COMMAND} ${PROJECT_BINARY_DIR})
  set_tests_properties(IncludeGraph.Layers IncludeGraph.SelfTest Labels.EveryTestHasOne
                       PROPERTIES LABELS unit)
else()
  message(WARNING "python3 not found: no include-graph and label tests (tests/structure)")
endif()

# The build from a clean folder in the ways docs/dev/building.md names
# (configure only, or one target that compiles nothing; label packaging):
# Unix Makefiles makes the packaging files whose folders only Ninja would
# create itself, and a core-only build configures with Eigen and FFTW alone.
set(configure_check ${CMAKE_CURRENT_SOURCE_DIR}/structure/configure_check.cmake)
set(same_compilers -DCMAKE_C_COMPILER=${CMAKE_C_COMPILER}|-DCMAKE_CXX_COMPILER=${CMAKE_CXX_COMPILER})
if(NOT METRACK_CORE_ONLY)
  add_test(NAME Packaging.MakefilesDocs
    COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
            -DBUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/configure-makefiles "-DGENERATOR=Unix Makefiles"
            "-DARGS=${same_compilers}|-DMETRACK_BUILD_TESTS=OFF" -DTARGET=metrack_doc_gz
            "-DEXPECT_FILES=packaging/doc/gz/README.md.gz" -P ${configure_check})
  set_tests_properties(Packaging.MakefilesDocs PROPERTIES LABELS packaging)
endif()
set(not_for_core CLI11 nlohmann_json HDF5 OpenSSL Qt6 QCustomPlotQt6 benchmark)
list(TRANSFORM not_for_core REPLACE "(.+)" "-DCMAKE_DISABLE_FIND_PACKAGE_\\1=ON")
list(JOIN not_for_core "|" not_for_core)
add_test(NAME Packaging.CoreOnlyConfiguresWithEigenAndFftwAlone
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DBUILD_DIR=${CMAKE_CURRENT_BINARY_DIR}/configure-core-only "-DGENERATOR=${CMAKE_GENERATOR}"
          "-DARGS=${same_compilers}|-DMETRACK_CORE_ONLY=ON|${not_for_core}"
          "-DFORBID=Checking for module '(sndfile|portaudio|alsa|jack)"
          -P ${configure_check})
set_tests_properties(Packaging.CoreOnlyConfiguresWithEigenAndFftwAlone PROPERTIES LABELS packaging)

metrack_add_test(metrack_core_tests
  SOURCES
    core/rig_test.cpp
    core/plausible_range_test.cpp
    core/validity_test.cpp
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
    core/review/range_statistics_test.cpp
    core/estimator/field_smoother_test.cpp
    core/estimator/live_precise_test.cpp
    core/estimator/spectral_wiener_test.cpp
    core/pose_bound_test.cpp
    core/estimator/pose_fit_test.cpp
    core/estimator/pose_smoother_test.cpp
  LIBS metrack_core)
# The pose estimators against the simulator's truth and the Cramér–Rao bound (seconds of
# simulated gait per preset: a program of its own, so the core tests stay quick).
metrack_add_test(metrack_pose_accuracy_tests
  SOURCES core/estimator/pose_accuracy_test.cpp
  LIBS metrack_core)
# The range table's documentation, which plausible_range_test checks.
target_compile_definitions(metrack_core_tests PRIVATE
  METRACK_FORMATS_DOC="${PROJECT_SOURCE_DIR}/docs/user/formats/formats.md")

foreach(sub core/characterization core/calibration core/live core/gait core/wiring)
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
      io/review/stride_edits_test.cpp
      io/jobs/process_job_test.cpp
      io/jobs/job_runner_test.cpp
      io/jobs/gait_job_test.cpp
      io/jobs/compare_job_test.cpp
      io/normative_band_test.cpp
      io/jobs/knee_angles_job_test.cpp
      io/jobs/calibrate_test.cpp
      io/jobs/record_job_test.cpp
    LIBS metrack_io)
  target_compile_definitions(metrack_io_tests PRIVATE METRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  metrack_add_test(metrack_engine_tests
    SOURCES io/engine/engine_test.cpp io/acquisition/acquisition_test.cpp
      io/acquisition/bench_test.cpp
    LIBS metrack_io)
  # The bench through PortAudio and a private PulseAudio server (skips
  # without pulseaudio, as tests/io/device's loopback tests).
  metrack_add_test(metrack_bench_loopback_tests
    SOURCES io/acquisition/bench_loopback_test.cpp
    LIBS metrack_io LABEL loopback)
  target_compile_definitions(metrack_bench_loopback_tests PRIVATE
    METRACK_PULSE_LOOPBACK_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/pulse_loopback.sh")
  # The wiring check (io/jobs/check_wiring.h): on the simulated rig, and through PortAudio and a
  # private PulseAudio server (skips without pulseaudio).
  metrack_add_test(metrack_wiring_tests
    SOURCES io/jobs/check_wiring_job_test.cpp
    LIBS metrack_io)
  metrack_add_test(metrack_wiring_loopback_tests
    SOURCES io/jobs/check_wiring_loopback_test.cpp
    LIBS metrack_io LABEL loopback)
  target_compile_definitions(metrack_wiring_loopback_tests PRIVATE
    METRACK_PULSE_LOOPBACK_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/pulse_loopback.sh")
  add_subdirectory(io/session_h5)
  add_subdirectory(io/export)
  add_subdirectory(io/device)
  add_subdirectory(io/lsl)
  add_subdirectory(app)
  add_subdirectory(fuzz)
  if(METRACK_BUILD_GUI)
    add_subdirectory(ui)
  endif()
endif()

if(benchmark_FOUND)
  add_subdirectory(bench)
endif()
