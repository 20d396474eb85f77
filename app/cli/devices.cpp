// metrack devices: the audio interfaces PortAudio sees.
#include <cstdio>
#include <memory>

#include "app/cli/common.h"
#include "core/plausible_range.h"
#include "io/device/portaudio_backend.h"

namespace metrack::app {

void add_devices(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  const auto dq = std::make_shared<io::DeviceQuery>();
  auto* devices = app.add_subcommand(
      "devices", "Audio interfaces PortAudio sees, with channels and whether 48 kHz float works");
  devices->add_option("--rate", dq->sample_rate_hz, "Sample rate to check")
      ->check(plausible(range::kSampleRateHz))
      ->capture_default_str();
  devices
      ->add_option("--inputs", dq->input_channels,
                   "Input channels to check (0: all the device has)")
      ->capture_default_str();
  devices
      ->add_option("--outputs", dq->output_channels,
                   "Output channels to check (0: all the device has)")
      ->capture_default_str();

  run.add(devices, [dq]() -> Outcome {
    // PortAudio is loaded here, not at start (io/device/portaudio_backend.h).
    const io::PortAudioBackend& portaudio = io::portaudio_backend();
    std::fputs(portaudio.format_devices(portaudio.list_devices(*dq), *dq).c_str(), stdout);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
