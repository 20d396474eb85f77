#include "io/jobs/export_audio.h"

#include <algorithm>

#include "core/error.h"
#include "io/audio_file.h"
#include "io/output_file.h"
#include "io/record/raw_sample_reader.h"

namespace metrack::io {

ExportAudioReport run_export_audio(const ExportAudioOptions& o, const JobContext& job) {
  if (o.session_path.empty()) throw Error("export-audio: give --session (an HDF5 session)");
  OutputFile out(o.out_path, {o.session_path}, o.force, FileKind::kAudio, "--out");
  const AudioContainer container = audio_container_for(o.out_path);
  RawSampleReader session("", o.session_path, "export");
  const int K = session.info().channels;
  std::vector<int> channels = o.channels;
  if (channels.empty())
    for (int c = 0; c < K; ++c) channels.push_back(c);
  for (int c : channels)
    if (c < 0 || c >= K)
      throw Error("--channels: " + std::to_string(c) + ", but " + o.session_path + " has " +
                  std::to_string(K) + " input channels (0 to " + std::to_string(K - 1) + ")");
  const int n_out = static_cast<int>(channels.size());
  if (container == AudioContainer::kFlac && n_out > 8)
    throw Error("--out " + o.out_path +
                ": FLAC holds at most 8 channels; choose them with "
                "--channels or write .wav");

  ExportAudioReport report;
  report.path = o.out_path;
  report.channels = n_out;
  report.sample_rate_hz = session.info().sample_rate_hz;
  AudioWriter writer(out.temp_path(), n_out, report.sample_rate_hz, container);
  constexpr std::int64_t kBlock = 12000;  // 0.25 s at 48 kHz
  std::vector<float> in(static_cast<std::size_t>(kBlock) * K),
      sel(static_cast<std::size_t>(kBlock) * n_out);
  const double total = std::max<double>(1.0, static_cast<double>(session.info().frames));
  std::int64_t next = 0;
  while (const std::int64_t got = session.read(in.data(), kBlock)) {
    for (std::int64_t f = 0; f < got; ++f)
      for (int k = 0; k < n_out; ++k)
        sel[static_cast<std::size_t>(f) * n_out + k] =
            in[static_cast<std::size_t>(f) * K + channels[k]];
    writer.write(sel.data(), got);
    next += got;
    job.progress(next / total);
    if (job.stop_requested()) {
      report.cancelled = true;
      return report;  // `out` removes the temporary file
    }
  }
  writer.close();
  out.commit();
  report.frames = next;
  return report;
}

}  // namespace metrack::io
