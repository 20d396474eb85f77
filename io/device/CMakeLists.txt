# metrack_devices (io/device): every device the engine can run on: PortAudio (with the device
# listing and the carrier output), the simulated rig, a replayed session and the Helmholtz
# bench (docs/dev/architecture.md#layers). May use io/formats and core; not the session files.
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET GLOBAL portaudio-2.0)
# snd_lib_error_set_handler: silences ALSA's probing noise in Pa_Initialize.
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET GLOBAL alsa)
# PortAudio's JACK host API talks through libjack; linking it lets us silence
# its "cannot connect to server" lines too. Optional.
pkg_check_modules(JACK IMPORTED_TARGET GLOBAL jack)

add_library(metrack_devices STATIC
  device.cpp
  device_list.cpp
  carrier_output.cpp
  portaudio_device.cpp
  sim_device.cpp
  bench_device.cpp
  replay_device.cpp
  rig_channel_check.cpp
)
target_include_directories(metrack_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_devices
  PUBLIC metrack_formats Threads::Threads
  PRIVATE PkgConfig::PORTAUDIO PkgConfig::ALSA)
if(JACK_FOUND)
  target_link_libraries(metrack_devices PRIVATE PkgConfig::JACK)
  target_compile_definitions(metrack_devices PRIVATE METRACK_HAVE_JACK=1)
endif()
