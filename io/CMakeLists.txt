# io: files, devices, jobs shared by the CLI and the GUI (docs/dev/architecture.md#layers).
# Libraries of their own (own tests): devices, HDF5 sessions.

# metrack_version (io/version.h): the project version, and the source tree's
# `git describe` found at build time. The generated header is rewritten only
# when the describe changes (cmake/metrack_git_describe.cmake) and only
# version.cpp includes it. METRACK_VERSION stays defined (the plain project
# version) in everything that links it.
find_package(Git QUIET)
set(METRACK_GIT_DESCRIBE_HEADER ${CMAKE_CURRENT_BINARY_DIR}/generated/metrack_git_describe.h)
add_custom_target(metrack_git_describe
  COMMAND ${CMAKE_COMMAND} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
          -DOUTPUT=${METRACK_GIT_DESCRIBE_HEADER} -DGIT_EXECUTABLE=${GIT_EXECUTABLE}
          -P ${PROJECT_SOURCE_DIR}/cmake/metrack_git_describe.cmake
  BYPRODUCTS ${METRACK_GIT_DESCRIBE_HEADER}
  VERBATIM)
add_library(metrack_version STATIC version.cpp)
add_dependencies(metrack_version metrack_git_describe)
target_include_directories(metrack_version PUBLIC ${PROJECT_SOURCE_DIR}
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_compile_definitions(metrack_version PUBLIC METRACK_VERSION="${PROJECT_VERSION}")

add_subdirectory(device)
add_subdirectory(session_h5)
add_library(metrack_io STATIC
  input_file.cpp
  output_file.cpp
  json_reader.cpp
  rig_json.cpp
  calibration_json.cpp
  pose_tsv.cpp
  recording_source.cpp
  tsv.cpp
  audio_file.cpp
  reference_tsv.cpp
  distances_tsv.cpp
  file_digest.cpp
  number_text.cpp
  simulate_options.cpp
  jobs/simulate.cpp
  jobs/process.cpp
  jobs/process_batch.cpp
  jobs/evaluate.cpp
  jobs/characterize.cpp
  jobs/calibrate.cpp
  jobs/study.cpp
  acquisition/source.cpp
  acquisition/acquisition.cpp
  acquisition/bench.cpp
  jobs/record.cpp
  jobs/export_audio.cpp
  export/csv_export.cpp export/bids_export.cpp export/clinician_report.cpp
  jobs/gait.cpp
  jobs/job_runner.cpp
  record/session_record.cpp
  record/session_replay.cpp
  device/sim_device.cpp
  device/bench_device.cpp
  device/replay_device.cpp
  engine/engine.cpp
  review/session_overview.cpp
  review/annotations.cpp
  interrupt_signals.cpp
)
target_include_directories(metrack_io PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
# OpenSSL's libcrypto: SHA-256 of the recordings a calibration set names.
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(metrack_io PUBLIC metrack_core metrack_version metrack_session_h5 metrack_portaudio
                      nlohmann_json::nlohmann_json PkgConfig::SNDFILE Threads::Threads
                      PRIVATE OpenSSL::Crypto)
