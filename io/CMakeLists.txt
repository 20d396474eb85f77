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

# io/ is libraries in dependency order (docs/dev/layers.md); each folder's CMakeLists
# opens with what it holds and what it may use, and links exactly the libraries below
# it that tests/structure/check_include_graph.py allows it to include:
#
#   metrack_formats       io/*.cpp            JSON, TSV, audio, input/output files   -> core
#   metrack_session_h5    io/session_h5/      HDF5 session files                     -> formats
#   metrack_devices       io/device/          simulated, replay, bench; PortAudio    -> formats
#                                             through portaudio_backend.h
#   metrack_portaudio     io/device/          PortAudio devices and their listing    -> devices
#   metrack_engine        io/engine/          the real-time frame engine, threads    -> devices
#   metrack_record        io/record/          sessions recorded and replayed         -> engine, session_h5
#   metrack_acquisition   io/acquisition/     where samples come from                -> record
#   metrack_review_io     io/review/          session overview, annotations          -> session_h5
#   metrack_lsl           io/lsl/             Lab Streaming Layer outlets and inlets -> formats
#   metrack_jobs          io/jobs/            the CLI's and the studio's jobs        -> acquisition, review_io, lsl
#   metrack_export        io/export/          CSV, Motion-BIDS, report numbers       -> jobs
#
# metrack_io names all of them (an INTERFACE library) for the studio and the tests; the
# command line links metrack_export and loads metrack_portaudio as a plugin (app/CMakeLists.txt).

# metrack_formats: the top-level io files (the io/formats layer): file formats, input and
# output files, number text, simulation options, signal handling. May use core only.
find_package(Threads REQUIRED)
# OpenSSL's libcrypto: SHA-256 of the recordings a calibration set names (file_digest).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
# The normative bands (io/normative_band.h): resources/normative/*.json compiled in.
file(GLOB METRACK_NORMATIVE_FILES CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/resources/normative/*.json)
list(SORT METRACK_NORMATIVE_FILES)
set(METRACK_NORMATIVE_CPP ${CMAKE_CURRENT_BINARY_DIR}/generated/normative_band_files.cpp)
add_custom_command(OUTPUT ${METRACK_NORMATIVE_CPP}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${METRACK_NORMATIVE_CPP} "-DINPUTS=${METRACK_NORMATIVE_FILES}"
          -DFUNCTION=normative_band_files -P ${PROJECT_SOURCE_DIR}/cmake/metrack_embed_files.cmake
  DEPENDS ${METRACK_NORMATIVE_FILES} ${PROJECT_SOURCE_DIR}/cmake/metrack_embed_files.cmake
  VERBATIM)
add_library(metrack_formats STATIC
  input_file.cpp
  output_file.cpp
  json_reader.cpp
  rig_json.cpp
  calibration_json.cpp
  pose_tsv.cpp
  tsv.cpp
  audio_file.cpp
  reference_tsv.cpp
  distances_tsv.cpp
  file_digest.cpp
  number_text.cpp
  simulate_options.cpp
  interrupt_signals.cpp
  plugin_library.cpp
  normative_band.cpp
  ${METRACK_NORMATIVE_CPP}
)
# Where the installed plugins are, relative to the installed programs
# (cmake/metrack_plugins.cmake).
set_source_files_properties(plugin_library.cpp PROPERTIES
  COMPILE_DEFINITIONS "METRACK_PLUGIN_RELATIVE_DIR=\"${METRACK_PLUGIN_RELATIVE_DIR}\"")
target_include_directories(metrack_formats PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_formats PUBLIC metrack_core metrack_version nlohmann_json::nlohmann_json
                      PkgConfig::SNDFILE Threads::Threads
                      PRIVATE OpenSSL::Crypto ${CMAKE_DL_LIBS})

add_subdirectory(session_h5)
add_subdirectory(device)
add_subdirectory(engine)
add_subdirectory(record)
add_subdirectory(acquisition)
add_subdirectory(review)
add_subdirectory(lsl)
add_subdirectory(jobs)
add_subdirectory(export)

add_library(metrack_io INTERFACE)
target_link_libraries(metrack_io INTERFACE metrack_export metrack_portaudio)
