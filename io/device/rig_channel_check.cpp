#include "io/device/rig_channel_check.h"

#include <algorithm>
#include <cctype>
#include <sstream>

#include "core/error.h"

namespace metrack::io {

namespace {

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool contains_ci(const std::string& text, const std::string& part) {
  return lower(text).find(lower(part)) != std::string::npos;
}

// PulseAudio's ALSA plugin ("pulse", and "default" where it routes to PulseAudio) offers up to
// PA_CHANNELS_MAX = 32 channels whatever the sink has; the server then remixes the stream to the
// sink's channel map.
constexpr int kPulsePluginChannels = 32;

}  // namespace

std::vector<std::string> missing_rig_channels(const Rig& rig, int inputs, int outputs) {
  std::vector<std::string> out;
  auto line = [](const char* dir, int ch, const std::string& who, int have) {
    return std::string(dir) + " " + std::to_string(ch) + " requested by " + who +
           ", the device has " + std::to_string(have);
  };
  for (const Actuator& a : rig.actuators)
    for (const Coil& c : a.coils) {
      const std::string coil = a.name + "." + std::string(1, c.axis);
      if (c.output_channel >= outputs)
        out.push_back(line("output", c.output_channel, "coil " + coil, outputs));
      if (c.current_channel >= inputs)
        out.push_back(line("input", c.current_channel, "the shunt of coil " + coil, inputs));
    }
  for (const SensorNode& s : rig.sensors)
    for (const Element& e : s.elements)
      if (e.input_channel >= inputs)
        out.push_back(line("input", e.input_channel,
                           "sensor element " + s.name + "." + std::string(1, e.axis), inputs));
  return out;
}

void require_rig_channels(const Rig& rig, const DeviceInfo& info) {
  const auto missing = missing_rig_channels(rig, info.input_channels, info.output_channels);
  if (missing.empty()) return;
  std::string m = info.name + " cannot carry the rig: ";
  for (std::size_t k = 0; k < missing.size(); ++k) m += (k ? "; " : "") + missing[k];
  throw Error(m);
}

RigDeviceCheck check_rig_on_device(const Rig& rig, const AudioDeviceEntry& d) {
  RigDeviceCheck r;
  const std::string name = "portaudio:" + d.name;
  r.problems = missing_rig_channels(rig, d.max_input_channels, d.max_output_channels);
  std::ostringstream rate;
  rate << rig.sample_rate_hz;
  if (d.max_input_channels > 0 && !d.input_rate_supported)
    r.problems.push_back("the rig's sample_rate_hz = " + rate.str() + ": " + name +
                         " cannot record at it (" + d.input_note + ")");
  if (d.max_output_channels > 0 && !d.output_rate_supported)
    r.problems.push_back("the rig's sample_rate_hz = " + rate.str() + ": " + name +
                         " cannot play at it (" + d.output_note + ")");
  const bool pulse = contains_ci(d.host_api, "ALSA") &&
                     (lower(d.name) == "pulse" || lower(d.name) == "default");
  if (pulse && (d.max_input_channels == kPulsePluginChannels ||
                d.max_output_channels == kPulsePluginChannels))
    r.warnings.push_back(
        name + " reports " + std::to_string(kPulsePluginChannels) +
        " channels: that is the most PulseAudio's ALSA plugin offers, whatever its sink "
        "carries. A sink with fewer channels (e.g. 24) takes the 32 and mixes the ones it lacks "
        "into the others. Check the sink's channel count (pactl list sinks short) and run "
        "metrack check-wiring: a channel beyond the sink is heard mixed or not at all.");
  return r;
}

const AudioDeviceEntry& pick_listed_device(const std::vector<AudioDeviceEntry>& devices,
                                           const std::string& host_api,
                                           const std::string& name) {
  std::vector<const AudioDeviceEntry*> on_api;
  for (const auto& d : devices)
    if (host_api.empty() || contains_ci(d.host_api, host_api)) on_api.push_back(&d);
  auto available = [&] {
    std::string s;
    for (std::size_t k = 0; k < devices.size(); ++k)
      s += (k ? ", " : "") + devices[k].host_api + ": " + devices[k].name;
    return s.empty() ? std::string("none") : s;
  };
  const std::string where = host_api.empty() ? "" : " on host API \"" + host_api + "\"";
  if (name.empty()) {
    for (const auto* d : on_api)
      if (d->default_output) return *d;
    for (const auto* d : on_api)
      if (d->default_input) return *d;
    throw Error("no default audio device" + where + "; available: " + available());
  }
  std::vector<const AudioDeviceEntry*> exact, partial;
  for (const auto* d : on_api) {
    if (lower(d->name) == lower(name))
      exact.push_back(d);
    else if (contains_ci(d->name, name))
      partial.push_back(d);
  }
  if (!exact.empty()) return *exact.front();
  if (partial.size() == 1) return *partial.front();
  if (partial.size() > 1)
    throw Error("device name \"" + name + "\"" + where + " is ambiguous: give more of the name; " +
                "available: " + available());
  throw Error("no audio device matching \"" + name + "\"" + where + "; available: " + available());
}

}  // namespace metrack::io
