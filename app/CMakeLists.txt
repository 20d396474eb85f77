add_executable(metrack
  cli_main.cpp
  cli/common.cpp
  cli/simulate.cpp
  cli/process.cpp
  cli/characterize.cpp
  cli/calibrate.cpp
  cli/study.cpp
  cli/devices.cpp
  cli/record.cpp
  cli/check_wiring.cpp
  cli/export_audio.cpp
  cli/gait.cpp
  cli/annotate.cpp
  cli/export.cpp
  cli/evaluate.cpp
  cli/lsl.cpp
  cli/stream.cpp)
target_link_libraries(metrack PRIVATE metrack_io CLI11::CLI11)
# --version: io/version.h (metrack_version, through metrack_io).

if(METRACK_BUILD_GUI)
  add_executable(metrack-studio studio_main.cpp)
  target_link_libraries(metrack-studio PRIVATE metrack_ui)
  # `metrack export --report`: the PDF is drawn with Qt (ui/report), so the
  # CLI links it only in a GUI build; without it --report is refused.
  target_link_libraries(metrack PRIVATE metrack_report)
  target_compile_definitions(metrack PRIVATE METRACK_HAVE_REPORT=1)
endif()

# `cmake --install` and the Debian package (packaging/make-deb.sh): the two
# programs; the libraries are static and private, tests and headers stay out.
include(GNUInstallDirs)
install(TARGETS metrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(METRACK_BUILD_GUI)
  install(TARGETS metrack-studio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
