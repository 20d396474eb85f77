# io/session_h5: the HDF5 session file (docs/user/formats/session-format.md), its own library so
# that tools can read and write sessions without the rest of io (as LabRecorder
# keeps xdfwriter apart). The C API is enough and avoids the C++ binding's ABI.
find_package(HDF5 REQUIRED COMPONENTS C)

add_library(metrack_session_h5 STATIC
  h5_handles.cpp
  h5_util.cpp
  h5_column_writer.cpp
  h5_integrity.cpp
  session_time.cpp
  session_writer.cpp
  session_reader.cpp
  session_reference.cpp
  characterization_session.cpp
  calibration_set.cpp
)
target_include_directories(metrack_session_h5 PUBLIC ${PROJECT_SOURCE_DIR})
target_include_directories(metrack_session_h5 PRIVATE ${HDF5_INCLUDE_DIRS})
target_compile_definitions(metrack_session_h5 PRIVATE ${HDF5_C_DEFINITIONS})
# metrack_formats (and through it core and the version): core/error.h, the InvalidReason names
# written into the file, the software_version the files record. Nothing else of io.
# nlohmann_json: the characterization session's /setup_json.
target_link_libraries(metrack_session_h5 PUBLIC metrack_formats
                      PRIVATE ${HDF5_C_LIBRARIES} nlohmann_json::nlohmann_json)
