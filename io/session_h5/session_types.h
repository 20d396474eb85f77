#pragma once
// Plain values shared by SessionWriter and SessionReader.
#include <complex>
#include <cstdint>
#include <limits>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace metrack::io {

// The stimulus of the recording (group /stimulus, metrack 0.3 on): whether
// the rig's coils were driven, and a Helmholtz coil's noise (a sensor sweep).
struct SessionStimulus {
  bool coils_driven = true;
  int helmholtz_output_channel = -1;  // -1 = no Helmholtz noise
  double helmholtz_noise_rms_v = 0.0;
};

// What is fixed for the whole session; sizes every per-frame dataset.
struct SessionLayout {
  double sample_rate_hz = 0.0;
  int frame_size = 0;                   // samples per pipeline frame
  int input_channels = 0;               // columns of /raw/samples
  // Channels the device delivered (root attribute device_input_channels,
  // metrack 0.3); the session stores its first input_channels. 0 = not
  // recorded (older files): the same as input_channels.
  int device_input_channels = 0;
  int coils = 0;                        // C
  std::vector<std::string> pair_names;  // P, rig order ("A0-S0", ...)
  bool raw = true;                      // record /raw/samples
  std::string rig_json;                 // the rig.json text, stored verbatim
  // The calibration applied while recording (metrack-calibration/1 JSON),
  // verbatim; empty = none (no /calibration_json in the file).
  std::string calibration_json;
  // The estimator of the per-frame results: "paper" or "precise" (the causal
  // one, core/estimator/live_precise.h). Files without it are "paper".
  std::string estimator = "paper";
  // What drove the coils; absent in files written before metrack 0.3 (and in
  // the re-recording of an audio file, which cannot know it).
  std::optional<SessionStimulus> stimulus;

  int pairs() const { return static_cast<int>(pair_names.size()); }
};

// What the device said about the recording (docs/user/formats/session-format.md,
// group /device): the latency its host reported and the blocks it lost.
// NaN: the device reports no latency (the simulated rig, a replay); -1: not
// known (the writer was not closed, or the file predates metrack 0.3).
struct SessionDeviceStats {
  double input_latency_s = std::numeric_limits<double>::quiet_NaN();
  double output_latency_s = std::numeric_limits<double>::quiet_NaN();
  // Output sample n returns (through a cable) as input sample n + this.
  double loopback_offset_samples = std::numeric_limits<double>::quiet_NaN();
  std::int64_t input_overflows = -1;    // host-flagged input overflows (samples lost)
  std::int64_t output_underflows = -1;  // host-flagged output underflows (gaps on the coils)
  std::int64_t dropped_frames = -1;     // frames the engine dropped (no free slot)
};

struct SessionMetadata {
  std::string subject, task, operator_name, notes;
  std::string start_time_utc;    // ISO-8601; the writer fills in "now" when empty
  std::string software_version;  // the writer fills in metrack's version when empty
  std::string source;            // where the samples came from (device label, replayed file)
};

// One frame's results; every span is sized from the layout and only viewed
// during append_frame (the writer copies).
struct FrameRecord {
  std::int64_t end_sample = 0;  // one past the window's last sample (SampleIndex)
  double time_s = 0.0;
  std::span<const double> distance_m;                    // P, NaN = invalid
  std::span<const std::uint8_t> reason;                  // P, 0 = valid (InvalidReason)
  std::span<const double> field_matrix;                  // P*9, row-major per pair
  std::span<const double> phase_residual_rad;            // P
  std::span<const std::complex<double>> coil_current_a;  // C
  std::span<const double> reference_distance_m;          // P, or empty = no reference
  // The relative pose (docs/dev/architecture.md#pose), NaN where a pair has none;
  // empty = none at all. Position: the sensor's centre in the actuator frame
  // (m, hemisphere +x); rotation: row-major, columns = the sensor's axes in
  // actuator coordinates.
  std::span<const double> pose_position_m;  // P*3
  std::span<const double> pose_rotation;    // P*9
};

struct SessionEvent {
  double time_s = 0.0;
  std::string label;
  bool operator==(const SessionEvent&) const = default;
};

// Everything per frame, read back. Series are pair- (or coil-) major, the shape
// plots and evaluations want; the file itself is frame-major.
struct SessionData {
  SessionLayout layout;
  SessionMetadata metadata;
  std::vector<std::int64_t> end_sample;                           // [frame]
  std::vector<double> time_s;                                     // [frame]
  std::vector<std::vector<double>> distance_m;                    // [pair][frame]
  std::vector<std::vector<std::uint8_t>> reason;                  // [pair][frame]
  std::vector<std::vector<double>> field_matrix;                  // [pair][frame*9 + 3*row + col]
  std::vector<std::vector<double>> phase_residual_rad;            // [pair][frame]
  std::vector<std::vector<std::complex<double>>> coil_current_a;  // [coil][frame]
  std::vector<std::vector<double>> reference_distance_m;          // [pair][frame]
  // Empty when the file has no pose datasets (written before metrack 0.2).
  std::vector<std::vector<double>> pose_position_m;  // [pair][frame*3 + k]
  std::vector<std::vector<double>> pose_rotation;    // [pair][frame*9 + 3*row + col]
  std::vector<SessionEvent> events;
  std::string end_reason;  // empty when the file was not closed cleanly
  bool closed_cleanly = false;
  bool recovered = false;
  std::string created_utc;  // when the writer created the file (identifies the recording)

  std::int64_t frame_count() const { return static_cast<std::int64_t>(time_s.size()); }
};

// A window of frames (SessionReader::read_frames), pair-major like SessionData.
struct SessionWindow {
  std::int64_t first_frame = 0;
  std::vector<double> time_s;                             // [frame]
  std::vector<std::vector<double>> distance_m;            // [pair][frame]
  std::vector<std::vector<double>> reference_distance_m;  // [pair][frame]
  std::vector<std::vector<std::uint8_t>> reason;          // [pair][frame]
};

// A window of the pose datasets (SessionReader::read_poses), pair-major like SessionData's.
struct SessionPoseWindow {
  std::int64_t first_frame = 0;
  std::vector<std::vector<double>> position_m;  // [pair][frame*3 + k]
  std::vector<std::vector<double>> rotation;    // [pair][frame*9 + 3*row + col]
};

}  // namespace metrack::io
