#pragma once
// The HDF5 characterization session, "metrack-characterization-session/1":
// one Helmholtz-coil noise sweep of one ME element beside a reference
// magnetometer (paper 2.2), its setup, and once analyzed its averaged spectra,
// transfer function and fit. Written by the studio's characterization
// workbench while it records and by `metrack characterize --session-out`;
// read by `metrack characterize --session` (which refits it), h5py and MATLAB.
// The layout for other tools is docs/user/formats/characterization-session-format.md (the
// names below are the ones it lists; change both together).
//
// Writer lifecycle [one worker thread; never the audio callback: HDF5 calls
// block and allocate]:
//   constructor   creates the file (never replaces one: an existing path is
//                 refused, named), writes the setup (/setup_json and root
//                 attributes), creates every dataset (the raw samples and the
//                 still empty results: SWMR allows no new objects later) and
//                 starts SWMR writing.
//   append()      stages frames; whole 0.1 s chunks go to HDF5 at once.
//   flush()       writes everything appended, flushes the datasets and the
//                 file and fsyncs: what was appended survives kill -9 and a
//                 power loss, and SWMR readers see it. The caller's cadence
//                 (the studio: twice a second).
//   finish()      stores the results, then closes with end_reason.
//   close()       closes without results (cancelled, device failed).
//   destructor    close("not finished") when neither was called; never throws.
// After a write error (disk full) the writer accepts only close()/finish()
// errors aside, and close() still leaves every frame flushed before readable.
//
// Crash safety: the file is SWMR (latest format); a file whose writer never
// closed it has an empty end_reason and frames = -1, and the reader opens it
// in SWMR read mode with every flushed frame (recovered() = true).
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/dsp/welch.h"

namespace metrack::io {

inline constexpr const char* kCharacterizationSessionFormat = "metrack-characterization-session/1";
inline constexpr const char* kCharacterizationSessionFormatPrefix =
    "metrack-characterization-session/";

struct CharacterizationSetup {
  std::string element;  // "S1-Y" (a rig element) or free text ("new sensor 7")
  std::string source;   // "bench (sim, S1-Y, seed 3)", "portaudio:pulse", "characterization.wav"
  double sample_rate_hz = 48000.0;
  double reference_sensitivity_v_per_t = 0.0;
  double sensor_full_scale_v = 1.0, reference_full_scale_v = 1.0;  // volts at sample 1.0
  double coil_t_per_a = 0.0;    // Helmholtz coil constant (0 = unknown)
  double driver_a_per_v = 0.0;  // coil driver transconductance (0 = unknown)
  double noise_low_hz = 6000.0, noise_high_hz = 9000.0, noise_rms_v = 0.0;
  double fade_s = 0.05;
  std::string operator_name, notes;
  std::string
      start_utc;  // ISO 8601, e.g. 2026-12-16T10:00:00.123Z; the writer fills in now if empty
  // The carriers the fit evaluates the element's phases at (the rig's coils in
  // rig order); empty = the default rig's six (7425 ... 7675 Hz).
  std::vector<double> carriers_hz;
  // Whether the rig's coils were driven during the sweep (their carriers then
  // lie in the spectra): false for the workbench, which drives only the
  // Helmholtz coil; a sweep recorded by `record` stores its /stimulus. Empty:
  // not known (sessions written before metrack 0.3). JSON key coils_driven.
  std::optional<bool> coils_driven;
};

// Names of the layout (docs/user/formats/characterization-session-format.md).
namespace characterization_session {
inline constexpr const char* kSetupJson = "/setup_json";
inline constexpr const char* kRawGroup = "/raw";
inline constexpr const char* kRawSamples = "/raw/samples";  // f32 [N, 2]
inline constexpr const char* kResultsGroup = "/results";
inline constexpr const char* kFrequency = "/results/frequency_hz";                 // f64 [B]
inline constexpr const char* kAsdMe = "/results/asd_me_v_per_rthz";                // f64 [B]
inline constexpr const char* kAsdReference = "/results/asd_reference_t_per_rthz";  // f64 [B]
inline constexpr const char* kTransfer = "/results/h_v_per_t";                     // f64 [B, 2]
inline constexpr const char* kAsdRatio = "/results/asd_ratio_v_per_t";             // f64 [B]
inline constexpr const char* kCoherence = "/results/coherence";                    // f64 [B]
inline constexpr const char* kFitJson = "/results/fit_json";                       // u8 [L]
inline constexpr double kRawChunkSeconds = 0.1;
}  // namespace characterization_session

class CharacterizationSessionWriter {
 public:
  // Creates `path` (refuses an existing file, names it; never replaces),
  // writes the setup, starts SWMR. Throws metrack::Error naming the file (also
  // for a setup number that is NaN, infinite or out of range).
  CharacterizationSessionWriter(const std::string& path, const CharacterizationSetup& setup);
  // Closes with end_reason "not finished" if neither finish nor close was called.
  ~CharacterizationSessionWriter();
  CharacterizationSessionWriter(const CharacterizationSessionWriter&) = delete;
  CharacterizationSessionWriter& operator=(const CharacterizationSessionWriter&) = delete;

  // 2 channels: 0 = ME element, 1 = reference; raw full-scale units.
  void append(const float* interleaved, std::size_t frames);
  // Makes everything appended so far durable and visible to readers.
  void flush();
  std::int64_t frames() const;          // appended
  std::int64_t frames_flushed() const;  // durable
  const std::string& path() const;
  bool is_open() const;

  // Stores the averaged spectra/transfer function and the fit, then closes.
  // Throws (the writer still open) for results of unequal lengths or an
  // empty fit_json; throws after closing for a write error.
  void finish(const dsp::TransferEstimate& transfer, const std::string& fit_json,
              const std::string& end_reason);
  // Closes without results (cancelled, device failed). Idempotent; throws
  // metrack::Error when the file could not be completed (it then holds every
  // frame flushed before the error).
  void close(const std::string& end_reason);

 private:
  struct State;
  std::unique_ptr<State> s_;
};

struct CharacterizationSessionData {
  CharacterizationSetup setup;
  std::int64_t frames = 0;
  std::string end_reason;
  bool has_results = false;
  dsp::TransferEstimate transfer;
  std::string fit_json;
};

// Thread notes: const after construction; may be read from any thread
// (Debian's HDF5 is thread-safe).
class CharacterizationSessionReader {
 public:
  // Throws metrack::Error naming the file for non-HDF5, foreign format,
  // damaged files (and the dataset or attribute at fault).
  explicit CharacterizationSessionReader(const std::string& path);
  ~CharacterizationSessionReader();
  CharacterizationSessionReader(const CharacterizationSessionReader&) = delete;
  CharacterizationSessionReader& operator=(const CharacterizationSessionReader&) = delete;

  const std::string& path() const { return path_; }
  const CharacterizationSetup& setup() const { return setup_; }
  std::int64_t frames() const { return frames_; }
  // Up to `frames` frames (2 floats each) from `first_frame`; returns frames read.
  std::int64_t read_raw(std::int64_t first_frame, std::int64_t frames, float* interleaved) const;
  // Everything but the raw samples.
  CharacterizationSessionData read_all() const;

  const std::string& end_reason() const { return end_reason_; }  // empty: not closed
  const std::string& created_utc() const { return created_utc_; }
  const std::string& closed_utc() const { return closed_utc_; }
  const std::string& software_version() const { return software_version_; }
  bool has_results() const { return has_results_; }
  // The writer never closed the file (killed, crashed, still recording).
  bool recovered() const { return recovered_; }

 private:
  struct File;
  std::string path_;
  std::unique_ptr<File> file_;
  CharacterizationSetup setup_;
  std::int64_t frames_ = 0;
  std::int64_t bins_ = 0, fit_bytes_ = 0;
  std::string end_reason_, created_utc_, closed_utc_, software_version_;
  bool has_results_ = false, recovered_ = false;
};

// True when `path` is an HDF5 file whose root `format` attribute names a
// characterization session (any version); false for anything else, including
// files that cannot be read (their reader then says why).
bool is_characterization_session(const std::string& path);

}  // namespace metrack::io
