// metrack export-audio: a session's raw samples to an audio file.
#include <cstdio>
#include <memory>

#include "app/cli/common.h"
#include "io/jobs/export_audio.h"

namespace metrack::app {

void add_export_audio(CLI::App& app, Commands& run) {
  const auto exp = std::make_shared<io::ExportAudioOptions>();
  auto* export_audio = app.add_subcommand(
      "export-audio", "A session's raw samples to an audio file (WAV, W64, RF64, CAF, FLAC)");
  export_audio->add_option("--session", exp->session_path, "HDF5 session with raw samples")
      ->required();
  export_audio
      ->add_option("--out", exp->out_path, "Audio file to write (.wav .w64 .rf64 .caf .flac)")
      ->required();
  export_audio
      ->add_option("--channels", exp->channels,
                   "Input channels to export, in this order (default: all)")
      ->delimiter(',');
  export_audio->add_flag("--force", exp->force, "Replace an existing --out");

  run.add(export_audio, [exp]() -> Outcome {
    const auto r = io::run_export_audio(*exp, cli_job("export-audio"));
    if (r.cancelled) return interrupted("nothing written");
    std::printf("wrote %s: %d channels, %lld samples (%.1f s) at %.0f Hz\n", r.path.c_str(),
                r.channels, static_cast<long long>(r.frames), r.frames / r.sample_rate_hz,
                r.sample_rate_hz);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
