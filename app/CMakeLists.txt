add_executable(metrack cli_main.cpp)
target_link_libraries(metrack PRIVATE metrack_io CLI11::CLI11)

if(METRACK_BUILD_GUI)
  add_executable(metrack-studio studio_main.cpp)
  target_link_libraries(metrack-studio PRIVATE metrack_ui)
endif()
