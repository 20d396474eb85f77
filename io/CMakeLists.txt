# io: files, devices, jobs shared by the CLI and the GUI (DESIGN 1).
add_library(metrack_io STATIC
  rig_json.cpp
  tsv.cpp
  audio_file.cpp
  reference_tsv.cpp
  distances_tsv.cpp
  jobs/simulate.cpp
  jobs/process.cpp
  jobs/evaluate.cpp
  jobs/characterize.cpp
  live_sim.cpp
)
target_include_directories(metrack_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_io PUBLIC metrack_core nlohmann_json::nlohmann_json PkgConfig::SNDFILE)
