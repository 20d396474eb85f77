# The PortAudio device. metrack_device_tests needs no sound server;
# metrack_devices_loopback_tests starts a private PulseAudio server per test
# (tests/support/pulse_loopback.sh) and skips if pulseaudio is not installed.
metrack_add_test(metrack_device_tests
  SOURCES carrier_output_test.cpp quiet_stderr_test.cpp
  LIBS metrack_portaudio)

metrack_add_test(metrack_devices_loopback_tests
  SOURCES portaudio_loopback_test.cpp
  LIBS metrack_portaudio LABEL loopback)
target_compile_definitions(metrack_devices_loopback_tests PRIVATE
  METRACK_PULSE_LOOPBACK_SCRIPT="${PROJECT_SOURCE_DIR}/tests/support/pulse_loopback.sh")
