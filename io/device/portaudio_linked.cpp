// linked_portaudio_backend() (io/device/portaudio_backend.h): the PortAudio
// code of metrack_portaudio, for the programs that link it and for the plugin
// metrack-portaudio.so, which hands out this same table.
#include <memory>

#include "io/device/portaudio_backend.h"

namespace metrack::io {

namespace {

std::unique_ptr<Device> make_device(const PortAudioOptions& options) {
  return std::make_unique<PortAudioDevice>(options);
}

std::vector<AudioDeviceEntry> list_devices(const DeviceQuery& query) {
  return list_audio_devices(query);
}

std::string format_devices(const std::vector<AudioDeviceEntry>& devices, const DeviceQuery& query) {
  return format_device_list(devices, query);
}

}  // namespace

const PortAudioBackend& linked_portaudio_backend() {
  static const PortAudioBackend backend{&make_device, &list_devices, &format_devices};
  return backend;
}

}  // namespace metrack::io
