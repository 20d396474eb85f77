// metrack devices: the audio interfaces PortAudio sees; with --rig, whether one of them can carry
// the rig (channels, rate), and with --wiring, the rig channels a wiring check found silent.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/acquisition/source.h"
#include "io/device/portaudio_backend.h"
#include "io/device/rig_channel_check.h"
#include "io/jobs/check_wiring.h"
#include "io/rig_json.h"

namespace metrack::app {

void add_devices(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::DeviceQuery query;
    std::string rig_path, device_spec = "portaudio", host_api, wiring_path;
  };
  const auto s = std::make_shared<State>();
  auto* devices = app.add_subcommand(
      "devices", "Audio interfaces PortAudio sees, with channels and whether 48 kHz float works");
  auto* rate = devices->add_option("--rate", s->query.sample_rate_hz, "Sample rate to check")
                   ->check(plausible(range::kSampleRateHz))
                   ->capture_default_str();
  devices
      ->add_option("--inputs", s->query.input_channels,
                   "Input channels to check (0: all the device has)")
      ->capture_default_str();
  devices
      ->add_option("--outputs", s->query.output_channels,
                   "Output channels to check (0: all the device has)")
      ->capture_default_str();
  auto* rig = devices->add_option(
      "--rig", s->rig_path,
      "rig.json: check the device's channels and rate against it (names every missing channel)");
  rig->excludes(rate);
  devices
      ->add_option("--device", s->device_spec,
                   "With --rig: the device to check, portaudio[:NAME] (default: the default one)")
      ->capture_default_str();
  devices->add_option("--host-api", s->host_api, "With --rig: the host API (ALSA, JACK, ...)");
  devices->add_option("--wiring", s->wiring_path,
                      "With --rig: a wiring report (metrack check-wiring --out) whose silent "
                      "channels to name");

  run.add(devices, [s, devices]() -> Outcome {
    // PortAudio is loaded here, not at start (io/device/portaudio_backend.h).
    const io::PortAudioBackend& portaudio = io::portaudio_backend();
    if (s->rig_path.empty()) {
      for (const char* name : {"--device", "--host-api", "--wiring"})
        if (devices->count(name) > 0) throw Error(std::string(name) + " needs --rig");
      std::fputs(portaudio.format_devices(portaudio.list_devices(s->query), s->query).c_str(),
                 stdout);
      return Outcome::kOk;
    }
    io::SourceOptions spec;
    io::parse_device_spec(s->device_spec, spec);
    if (spec.kind != io::SourceKind::kAudioInterface)
      throw Error("--device " + s->device_spec + ": devices checks an audio interface, "
                  "portaudio[:NAME]");
    const Rig r = io::read_rig_file(s->rig_path);
    io::DeviceQuery q = s->query;
    q.sample_rate_hz = r.sample_rate_hz;
    const auto list = portaudio.list_devices(q);
    std::fputs(portaudio.format_devices(list, q).c_str(), stdout);
    const io::AudioDeviceEntry& d = io::pick_listed_device(list, s->host_api, spec.device_name);
    const io::RigDeviceCheck check = io::check_rig_on_device(r, d);
    std::printf("\n%s against portaudio:%s (%s; %d in, %d out):\n", s->rig_path.c_str(),
                d.name.c_str(), d.host_api.c_str(), d.max_input_channels, d.max_output_channels);
    for (const auto& p : check.problems) std::printf("  missing: %s\n", p.c_str());
    for (const auto& w : check.warnings) std::printf("  warning: %s\n", w.c_str());
    std::vector<std::string> silent;
    if (!s->wiring_path.empty()) silent = io::silent_channels_in_report(s->wiring_path);
    for (const auto& line : silent)
      std::printf("  measured silent by %s: %s\n", s->wiring_path.c_str(), line.c_str());
    if (check.ok() && silent.empty())
      std::printf("  the device has every channel the rig names, at %g Hz\n", r.sample_rate_hz);
    return check.ok() && silent.empty() ? Outcome::kOk : Outcome::kFailed;
  });
}

}  // namespace metrack::app
