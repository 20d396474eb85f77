#include "io/device/portaudio_backend.h"

#include <atomic>
#include <mutex>

#include "io/plugin_library.h"

namespace metrack::io {

namespace {

std::atomic<const PortAudioBackend*> chosen{nullptr};

const PortAudioBackend* load_plugin_backend() {
  using Entry = const PortAudioBackend* (*)();
  const auto entry = reinterpret_cast<Entry>(load_plugin_entry(
      kPortAudioPluginFile, kPortAudioPluginEntry, "an audio interface (PortAudio)"));
  return entry();
}

}  // namespace

void use_portaudio_backend(const PortAudioBackend& backend) {
  chosen.store(&backend);
}

const PortAudioBackend& portaudio_backend() {
  if (const PortAudioBackend* b = chosen.load()) return *b;
  static std::mutex m;
  const std::lock_guard lock(m);
  if (chosen.load() == nullptr) chosen.store(load_plugin_backend());
  return *chosen.load();
}

std::unique_ptr<Device> make_portaudio_device(const PortAudioOptions& options) {
  return portaudio_backend().make_device(options);
}

std::vector<AudioDeviceEntry> list_portaudio_devices(const DeviceQuery& query) {
  return portaudio_backend().list_devices(query);
}

}  // namespace metrack::io
