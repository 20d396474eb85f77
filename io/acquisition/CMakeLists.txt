# metrack_acquisition (io/acquisition): where samples come from (the simulated rig, a file,
# a device, the Helmholtz bench) and the acquisition that runs the engine on one of them.
# May use io/record (and so the engine, the devices, the session files, the formats).
add_library(metrack_acquisition STATIC
  source.cpp
  acquisition.cpp
  bench.cpp)
target_include_directories(metrack_acquisition PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_acquisition PUBLIC metrack_record)
