#pragma once
// `metrack export-audio`: a session's raw samples to an audio file, e.g. a
// Helmholtz-coil sweep recorded on real hardware for another tool, or the raw
// recording of a session for `process --audio`. All channels or a chosen
// subset, in the session's full-scale units (float32; FLAC: 24-bit PCM), at
// the session's sample rate. Through io/output_file.h (never over a file
// unless forced; complete or not at all).
#include <string>
#include <vector>

#include "io/jobs/job.h"

namespace metrack::io {

struct ExportAudioOptions {
  std::string session_path;
  std::string out_path;       // .wav .w64 .rf64 .caf .flac
  std::vector<int> channels;  // input channels in this order; empty = all
  bool force = false;
};

struct ExportAudioReport {
  std::string path;
  int channels = 0;
  std::int64_t frames = 0;
  double sample_rate_hz = 0.0;
  bool cancelled = false;  // nothing written
};

ExportAudioReport run_export_audio(const ExportAudioOptions& options, const JobContext& job = {});

}  // namespace metrack::io
