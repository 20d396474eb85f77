# metrack_devices (io/device): every device the engine can run on: PortAudio (with the device
# listing and the carrier output), the simulated rig, a replayed session and the Helmholtz
# bench (docs/dev/architecture.md#layers). May use io/formats and core; not the session files.
#
# The PortAudio code is a library of its own, metrack_portaudio, that programs link or load
# as the plugin metrack-portaudio.so (portaudio_backend.h; decision 0033): metrack_devices
# itself links no PortAudio, ALSA or JACK, and reaches them through portaudio_backend.h.
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET GLOBAL portaudio-2.0)
# snd_lib_error_set_handler: silences ALSA's probing noise in Pa_Initialize.
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET GLOBAL alsa)
# PortAudio's JACK host API talks through libjack; linking it lets us silence
# its "cannot connect to server" lines too. Optional.
pkg_check_modules(JACK IMPORTED_TARGET GLOBAL jack)

add_library(metrack_devices STATIC
  device.cpp
  carrier_output.cpp
  sim_device.cpp
  bench_device.cpp
  replay_device.cpp
  rig_channel_check.cpp
  portaudio_backend.cpp
)
target_include_directories(metrack_devices PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_devices PUBLIC metrack_formats Threads::Threads)

# PortAudio devices and their listing (portaudio_device.h, device_list.h), and
# linked_portaudio_backend(): what the studio and the tests link.
add_library(metrack_portaudio STATIC
  device_list.cpp
  portaudio_device.cpp
  portaudio_linked.cpp
)
target_include_directories(metrack_portaudio PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_portaudio
  PUBLIC metrack_devices
  PRIVATE PkgConfig::PORTAUDIO PkgConfig::ALSA)
if(JACK_FOUND)
  target_link_libraries(metrack_portaudio PRIVATE PkgConfig::JACK)
  target_compile_definitions(metrack_portaudio PRIVATE METRACK_HAVE_JACK=1)
endif()

# The plugin the command line loads when a command uses an audio interface.
metrack_add_plugin(metrack-portaudio SOURCES portaudio_plugin.cpp LIBS metrack_portaudio)
