# End-to-end tests of the command line, as a user runs it.
metrack_add_test(metrack_cli_tests
  SOURCES cli_test.cpp characterize_cli_test.cpp calibrate_cli_test.cpp record_cli_test.cpp
    record_pulse_cli_test.cpp
    file_safety_cli_test.cpp characterize_session_cli_test.cpp gait_export_cli_test.cpp
    gait_events_cli_test.cpp
    study_workflow_test.cpp session_check_cli_test.cpp interrupt_cli_test.cpp
    concurrent_cli_test.cpp options_cli_test.cpp check_wiring_cli_test.cpp
    plugin_cli_test.cpp
  LIBS metrack_io LABEL cli
  ALSO loopback "^PulseRecordCli\\." loopback "^PulseWiringCli\\."
       # Over 20 s each (docs/dev/building.md).
       slow "^RecordCli\\.(TenMinuteSimulatedSessionHoldsEveryFrame|CalibratedSessionCarriesItsCalibrationIntoReplay)$"
       slow "^StudyCli\\.Table1OnTheSimulatedRig$"
       slow "^StudyWorkflow\\.RunsLocallyOnASmallSimulatedStudy$"
       slow "^CalibrateCli\\.(CalibrationSetStoresTheTrainingAndRetrainsItExactly|TrainsOnRecordedSessionsWithTheirStoredReference|AlignAutoFindsTheOffsetOfAShiftedReference)$")
target_compile_definitions(metrack_cli_tests PRIVATE METRACK_CLI="$<TARGET_FILE:metrack>")
add_dependencies(metrack_cli_tests metrack)
# The plugins the command line loads (plugin_cli_test.cpp; decision 0033).
target_compile_definitions(metrack_cli_tests PRIVATE
  METRACK_PORTAUDIO_PLUGIN="$<TARGET_FILE:metrack-portaudio>"
  METRACK_PLUGIN_RELATIVE_DIR="${METRACK_PLUGIN_RELATIVE_DIR}")
if(TARGET metrack-report)
  target_compile_definitions(metrack_cli_tests PRIVATE
    METRACK_REPORT_PLUGIN="$<TARGET_FILE:metrack-report>")
endif()
target_compile_definitions(metrack_cli_tests PRIVATE
  METRACK_PULSE_LOOPBACK_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/pulse_loopback.sh")
target_compile_definitions(metrack_cli_tests PRIVATE METRACK_H5PY_PYTHON="${METRACK_H5PY_PYTHON}"
  METRACK_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# The study workflow test (examples/study/Snakefile) runs Debian's snakemake
# (packaging/install-deps.sh); without it the test fails and says so.
find_program(METRACK_SNAKEMAKE snakemake)
target_compile_definitions(metrack_cli_tests PRIVATE METRACK_SNAKEMAKE="${METRACK_SNAKEMAKE}")

# --version of both programs: the project version and, from a git checkout,
# `git describe --always --dirty` (io/version.h); the studio's --help and
# --version work without a display (help2man runs them at build time).
string(REPLACE "." "\\." escaped_version "${PROJECT_VERSION}")
set(version_re "^PROGRAM ${escaped_version}( \\(git [0-9A-Za-z._+-]+\\))?\n$")
string(REPLACE "PROGRAM" "metrack" cli_version_re "${version_re}")
add_test(NAME Version.metrack
  COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:metrack> -DARGS=--version
          "-DEXPECT=${cli_version_re}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_version.cmake)
if(METRACK_BUILD_GUI)
  string(REPLACE "PROGRAM" "metrack-studio" studio_version_re "${version_re}")
  add_test(NAME Version.metrack-studio
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:metrack-studio> -DARGS=--version
            "-DEXPECT=${studio_version_re}" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_version.cmake)
  add_test(NAME Version.metrack-studio-help-without-display
    COMMAND ${CMAKE_COMMAND} -DPROGRAM=$<TARGET_FILE:metrack-studio> -DARGS=--help
            "-DEXPECT=--no-start.*--tile" -P ${CMAKE_CURRENT_SOURCE_DIR}/check_version.cmake)
  set_tests_properties(Version.metrack-studio Version.metrack-studio-help-without-display
                       PROPERTIES LABELS cli)
endif()
set_tests_properties(Version.metrack PROPERTIES LABELS cli)

# `metrack lsl` and `metrack stream` (app/cli/lsl.cpp, stream.cpp) open discovery and
# data sockets: each test runs in a private network namespace, as tests/io/lsl's.
add_executable(metrack_lsl_cli_tests lsl_cli_test.cpp)
target_link_libraries(metrack_lsl_cli_tests PRIVATE metrack_io GTest::gtest GTest::gtest_main)
target_include_directories(metrack_lsl_cli_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_compile_definitions(metrack_lsl_cli_tests PRIVATE METRACK_CLI="$<TARGET_FILE:metrack>")
add_dependencies(metrack_lsl_cli_tests metrack)
set_target_properties(metrack_lsl_cli_tests PROPERTIES
  CROSSCOMPILING_EMULATOR ${PROJECT_SOURCE_DIR}/tests/support/in_private_netns.sh)
gtest_discover_tests(metrack_lsl_cli_tests DISCOVERY_TIMEOUT 60 DISCOVERY_MODE PRE_TEST PROPERTIES LABELS cli TIMEOUT 120)
# Start-up cost (decision 0033): the command line links no Qt and no PortAudio
# (nor ALSA, JACK, PulseAudio or QCustomPlot), neither directly nor through
# another library; the plugins that do are loaded by the commands that need
# them, and the checks see those libraries in the plugins' NEEDED lists.
find_program(METRACK_READELF NAMES readelf ${CMAKE_READELF})
set(check_needed ${CMAKE_CURRENT_SOURCE_DIR}/check_needed.cmake)
add_test(NAME Startup.CliLinksNoQtOrPortAudio
  COMMAND ${CMAKE_COMMAND} -DFILE=$<TARGET_FILE:metrack> -DREADELF=${METRACK_READELF}
          "-DFORBID=Qt6|QCustomPlot|portaudio|asound|jack|pulse" -P ${check_needed})
add_test(NAME Startup.PortAudioPluginLinksPortAudio
  COMMAND ${CMAKE_COMMAND} -DFILE=$<TARGET_FILE:metrack-portaudio> -DREADELF=${METRACK_READELF}
          "-DREQUIRE=^libportaudio" "-DFORBID=Qt6" -P ${check_needed})
set_tests_properties(Startup.CliLinksNoQtOrPortAudio Startup.PortAudioPluginLinksPortAudio
                     PROPERTIES LABELS unit)
if(TARGET metrack-report)
  add_test(NAME Startup.ReportPluginLinksQt
    COMMAND ${CMAKE_COMMAND} -DFILE=$<TARGET_FILE:metrack-report> -DREADELF=${METRACK_READELF}
            "-DREQUIRE=^libQt6Gui" "-DFORBID=portaudio" -P ${check_needed})
  set_tests_properties(Startup.ReportPluginLinksQt PROPERTIES LABELS unit)
endif()
