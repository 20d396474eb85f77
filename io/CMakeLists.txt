# io: files, devices, jobs shared by the CLI and the GUI (DESIGN 1).
# Libraries of their own (own tests): devices, HDF5 sessions.
foreach(sub device session_h5)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${sub}/CMakeLists.txt)
    add_subdirectory(${sub})
  endif()
endforeach()
add_library(metrack_io STATIC
  rig_json.cpp
  calibration_json.cpp
  tsv.cpp
  audio_file.cpp
  reference_tsv.cpp
  distances_tsv.cpp
  jobs/simulate.cpp
  jobs/process.cpp
  jobs/evaluate.cpp
  jobs/characterize.cpp
  jobs/calibrate.cpp
  jobs/study.cpp
  live_sim.cpp
  device/sim_device.cpp
  device/replay_device.cpp
  engine/engine.cpp
)
target_include_directories(metrack_io PUBLIC ${PROJECT_SOURCE_DIR})
find_package(Threads REQUIRED)
target_link_libraries(metrack_io PUBLIC metrack_core nlohmann_json::nlohmann_json PkgConfig::SNDFILE
                      Threads::Threads)
