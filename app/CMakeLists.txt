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
  cli/gait_events.cpp
  cli/export.cpp
  cli/compare.cpp
  cli/report_loader.cpp
  cli/evaluate.cpp
  cli/lsl.cpp
  cli/stream.cpp)
# --version: io/version.h (metrack_version, through metrack_export).
#
# Start-up cost (docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md): the
# command line links no Qt and no PortAudio. It links metrack_export (io without
# metrack_portaudio) and loads the plugins metrack-portaudio.so (a command that
# opens or lists an audio interface) and metrack-report.so (`export --report`)
# on first use; Startup.CliLinksNoQtOrPortAudio checks its NEEDED list.
target_link_libraries(metrack PRIVATE metrack_export CLI11::CLI11)
# -O1: the dynamic linker's hash tables optimized; --as-needed: no NEEDED entry
# for a library the program does not call.
target_link_options(metrack PRIVATE LINKER:-O1 LINKER:--as-needed)
add_dependencies(metrack metrack-portaudio)

if(METRACK_BUILD_GUI)
  add_executable(metrack-studio studio_main.cpp)
  target_link_libraries(metrack-studio PRIVATE metrack_ui)
  # `metrack export --report`: the PDF is drawn with Qt (ui/report), in the
  # plugin metrack-report.so, built only in a GUI build; without it --report is
  # refused. The CLI uses the plugin's header only.
  target_compile_definitions(metrack PRIVATE METRACK_HAVE_REPORT=1)
  add_dependencies(metrack metrack-report)
endif()

# `cmake --install` and the Debian package (packaging/make-deb.sh): the two
# programs and the plugins (${METRACK_PLUGIN_INSTALL_DIR}, installed by
# metrack_add_plugin, cmake/metrack_plugins.cmake); the libraries are static
# and private, tests and headers stay out.
include(GNUInstallDirs)
install(TARGETS metrack RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
if(METRACK_BUILD_GUI)
  install(TARGETS metrack-studio RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
