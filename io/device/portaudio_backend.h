#pragma once
// Where a program's PortAudio code is: linked in (metrack_portaudio: the studio,
// the tests), or in the plugin metrack-portaudio.so, loaded on the first call
// below, so that a command that uses no audio interface never loads PortAudio,
// ALSA, JACK or PulseAudio (the command line;
// docs/dev/decisions/0033-plugins-for-qt-and-portaudio.md).
//
// Code that opens or lists audio interfaces without knowing which program it
// runs in (io/acquisition, `metrack devices`) calls make_portaudio_device() and
// list_portaudio_devices(); the classes and functions of portaudio_device.h
// and device_list.h are the backend's and stay usable where metrack_portaudio
// is linked.
//
// Thread notes: use_portaudio_backend() once, before any other thread starts
// (in main); the rest from any thread.
#include <memory>
#include <string>
#include <vector>

#include "io/device/device.h"
#include "io/device/device_list.h"
#include "io/device/portaudio_device.h"

namespace metrack::io {

// The PortAudio code one program uses. Built from the same source as the
// program (the plugin is checked for that, io/plugin_library.h), so C++ types
// cross: every function may throw metrack::Error as its linked twin does.
struct PortAudioBackend {
  // std::make_unique<PortAudioDevice>(options)
  std::unique_ptr<Device> (*make_device)(const PortAudioOptions& options);
  // list_audio_devices(query)
  std::vector<AudioDeviceEntry> (*list_devices)(const DeviceQuery& query);
  // format_device_list(devices, query): `metrack devices`' table
  std::string (*format_devices)(const std::vector<AudioDeviceEntry>& devices,
                                const DeviceQuery& query);
};

// The PortAudio code linked into this program (defined in metrack_portaudio).
const PortAudioBackend& linked_portaudio_backend();

// Makes the calls below use `backend` (e.g. linked_portaudio_backend()).
// Without a call they load the plugin metrack-portaudio.so on first use.
void use_portaudio_backend(const PortAudioBackend& backend);

// The backend in use; loads the plugin on first use. Throws metrack::Error
// naming the plugin and the folders searched when it is missing.
const PortAudioBackend& portaudio_backend();

std::unique_ptr<Device> make_portaudio_device(const PortAudioOptions& options);
std::vector<AudioDeviceEntry> list_portaudio_devices(const DeviceQuery& query = {});

// The plugin's file and its extern "C" entry, which returns the backend:
//   const metrack::io::PortAudioBackend* metrack_portaudio_backend_v1();
inline constexpr char kPortAudioPluginFile[] = "metrack-portaudio.so";
inline constexpr char kPortAudioPluginEntry[] = "metrack_portaudio_backend_v1";

}  // namespace metrack::io
