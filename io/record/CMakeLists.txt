# metrack_record (io/record): a session written while the engine runs, a session replayed as
# a device, and the raw-sample reader of a session or a recording (raw_sample_reader.h).
# May use io/engine and io/session_h5 (and what they use).
add_library(metrack_record STATIC
  session_record.cpp
  session_replay.cpp
  raw_sample_reader.cpp)
target_include_directories(metrack_record PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_record PUBLIC metrack_engine metrack_session_h5)
