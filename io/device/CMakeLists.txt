# The PortAudio device and the device listing (docs/dev/architecture.md#layers). A library of its
# own so that builds and tools without sound libraries can skip it.
pkg_check_modules(PORTAUDIO REQUIRED IMPORTED_TARGET GLOBAL portaudio-2.0)
# snd_lib_error_set_handler: silences ALSA's probing noise in Pa_Initialize.
pkg_check_modules(ALSA REQUIRED IMPORTED_TARGET GLOBAL alsa)
# PortAudio's JACK host API talks through libjack; linking it lets us silence
# its "cannot connect to server" lines too. Optional.
pkg_check_modules(JACK IMPORTED_TARGET GLOBAL jack)

add_library(metrack_portaudio STATIC
  device_list.cpp
  carrier_output.cpp
  portaudio_device.cpp
)
target_include_directories(metrack_portaudio PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(metrack_portaudio
  PUBLIC metrack_core
  PRIVATE PkgConfig::PORTAUDIO PkgConfig::ALSA)
if(JACK_FOUND)
  target_link_libraries(metrack_portaudio PRIVATE PkgConfig::JACK)
  target_compile_definitions(metrack_portaudio PRIVATE METRACK_HAVE_JACK=1)
endif()
