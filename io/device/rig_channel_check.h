#pragma once
// What a rig needs of an audio interface, in the words of the rig (`metrack devices --rig`, the
// wiring check; docs/user/real-rig.md#3-check-the-interface): every channel the rig names that
// the device lacks ("output 28 requested by coil A3.y, the device has 24"), a sample rate it
// cannot run, and channel counts that may not be real (PulseAudio's ALSA plugin offers 32
// channels whatever its sink carries).
#include <string>
#include <vector>

#include "core/rig.h"
#include "io/device/device.h"
#include "io/device/device_list.h"

namespace metrack::io {

struct RigDeviceCheck {
  std::vector<std::string> problems;  // the rig cannot run on the device
  std::vector<std::string> warnings;  // it may, but check
  bool ok() const { return problems.empty(); }
};

// The rig's channels against `inputs` and `outputs` channels, one line per missing channel.
std::vector<std::string> missing_rig_channels(const Rig& rig, int inputs, int outputs);

// Throws metrack::Error with every missing_rig_channels line of `info`'s device.
void require_rig_channels(const Rig& rig, const DeviceInfo& info);

// A listed device (list_audio_devices() queried at the rig's rate) against the rig: missing
// channels, the rate (input_note / output_note), and the PulseAudio warning.
RigDeviceCheck check_rig_on_device(const Rig& rig, const AudioDeviceEntry& device);

// The entry `metrack devices --device portaudio:NAME --host-api API` means: an exact name wins,
// else a unique substring (case-insensitive); empty name: the default output device of the host
// API (or the first default). Throws metrack::Error naming what was asked and what is there.
const AudioDeviceEntry& pick_listed_device(const std::vector<AudioDeviceEntry>& devices,
                                           const std::string& host_api, const std::string& name);

}  // namespace metrack::io
