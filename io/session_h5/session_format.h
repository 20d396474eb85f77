#pragma once
// The HDF5 session file, "metrack-session/1". Names shared by the
// writer, the reader and the tests; docs/user/formats/session-format.md is the
// description for other tools (h5py, MATLAB, HDFView) and must change with it.
//
// Layout (F frames, P pairs in rig order, C coils, N raw sample instants,
// K input channels, E events):
//   /                       attrs: format = "metrack-session/1", software_version,
//                           created_utc, sample_rate_hz (f64), frame_size (i64),
//                           input_channels (i64), coil_count (i64),
//                           device_input_channels (i64, 0.3: the device's
//                           channels; /raw/samples holds the first K),
//                           pair_names (string[P]);
//                           written at close only: end_reason, closed_utc.
//                           A file without end_reason was not closed cleanly.
//   /rig_json               scalar string: the rig.json text of the session
//                           (with the characterized element parameters)
//   /calibration_json       scalar string, only when a calibration was applied
//   /metadata               group, string attrs: subject, task, operator, notes,
//                           start_time_utc, software_version, source (0.2)
//   /device                 group (0.3), attrs written at close: input_latency_s,
//                           output_latency_s, loopback_offset_samples (f64, NaN =
//                           the device reports none), input_overflows,
//                           output_underflows, dropped_frames (i64, -1 = unknown)
//   /stimulus               group (0.3), attrs: coils_driven (i64 0/1),
//                           helmholtz_output_channel (i64, -1 = none),
//                           helmholtz_noise_rms_v (f64)
//   /raw/samples            f32 [N, K]  (only when raw samples were recorded)
//   /frames/end_sample      i64 [F]     one past the frame window's last sample
//   /frames/time_s          f64 [F]
//   /frames/distance_m      f64 [F, P]  NaN = invalid (see reason)
//   /frames/reason          u8  [F, P]  0 = valid, else core InvalidReason; attr codes
//   /frames/field_matrix    f64 [F, P, 3, 3]  row-major per pair
//   /frames/phase_residual_rad  f64 [F, P]
//   /frames/pose_position_m f64 [F, P, 3]     (0.2) NaN where no pose
//   /frames/pose_rotation   f64 [F, P, 3, 3]  (0.2) NaN where no pose
//   /frames/coil_current_a  f64 [F, C, 2]  (re, im) of the coil current phasor
//   /frames/reference_distance_m  f64 [F, P]  NaN when there is no reference
//   /events/time_s          f64 [E]
//   /events/label           fixed-length UTF-8 string (kEventLabelBytes) [E]
//
// Every array is chunked along its first (unlimited) dimension and stored
// with fletcher32, and all but the raw samples with shuffle + deflate. The file is written in SWMR
// mode (libver latest) so that a killed writer leaves a file an SWMR reader opens.
#include <cstddef>

namespace metrack::io::session {

inline constexpr const char* kFormat = "metrack-session/1";
inline constexpr const char* kFormatPrefix = "metrack-session/";

// Root attributes.
inline constexpr const char* kAttrFormat = "format";
inline constexpr const char* kAttrSoftwareVersion = "software_version";
inline constexpr const char* kAttrCreatedUtc = "created_utc";
inline constexpr const char* kAttrSampleRate = "sample_rate_hz";
inline constexpr const char* kAttrFrameSize = "frame_size";
inline constexpr const char* kAttrInputChannels = "input_channels";
inline constexpr const char* kAttrCoilCount = "coil_count";
inline constexpr const char* kAttrPairNames = "pair_names";
inline constexpr const char* kAttrEndReason = "end_reason";
inline constexpr const char* kAttrClosedUtc = "closed_utc";
// Optional (metrack 0.3 on): absent means "paper".
inline constexpr const char* kAttrEstimator = "estimator";
// Optional (metrack 0.3 on): the device's channel count; /raw/samples holds
// its first input_channels (column k = device input k). Absent: all of them.
inline constexpr const char* kAttrDeviceInputChannels = "device_input_channels";

inline constexpr const char* kRigJson = "/rig_json";
inline constexpr const char* kCalibrationJson = "/calibration_json";

inline constexpr const char* kMetadataGroup = "/metadata";
inline constexpr const char* kMetaSubject = "subject";
inline constexpr const char* kMetaTask = "task";
inline constexpr const char* kMetaOperator = "operator";
inline constexpr const char* kMetaNotes = "notes";
inline constexpr const char* kMetaStartTime = "start_time_utc";
inline constexpr const char* kMetaSoftwareVersion = "software_version";
// Where the samples came from ("sim (gait 1 m/s, ...)", "portaudio:UMC1820",
// "replay:walk1.h5"); absent in files written before metrack 0.2.
inline constexpr const char* kMetaSource = "source";

// The device's figures of the recording (metrack 0.3; absent in older files).
inline constexpr const char* kDeviceGroup = "/device";
inline constexpr const char* kDevInputLatency = "input_latency_s";
inline constexpr const char* kDevOutputLatency = "output_latency_s";
inline constexpr const char* kDevLoopbackOffset = "loopback_offset_samples";
inline constexpr const char* kDevInputOverflows = "input_overflows";
inline constexpr const char* kDevOutputUnderflows = "output_underflows";
inline constexpr const char* kDevDroppedFrames = "dropped_frames";

// What drove the coils (metrack 0.3; absent in older files): attributes
// coils_driven (i64 0/1), helmholtz_output_channel (i64, -1 = none),
// helmholtz_noise_rms_v (f64, V rms at the output), written at creation.
inline constexpr const char* kStimulusGroup = "/stimulus";
inline constexpr const char* kStimCoilsDriven = "coils_driven";
inline constexpr const char* kStimHelmholtzChannel = "helmholtz_output_channel";
inline constexpr const char* kStimHelmholtzRms = "helmholtz_noise_rms_v";

inline constexpr const char* kRawGroup = "/raw";
inline constexpr const char* kRawSamples = "/raw/samples";

inline constexpr const char* kFramesGroup = "/frames";
inline constexpr const char* kEndSample = "/frames/end_sample";
inline constexpr const char* kTime = "/frames/time_s";
inline constexpr const char* kDistance = "/frames/distance_m";
inline constexpr const char* kReason = "/frames/reason";
inline constexpr const char* kFieldMatrix = "/frames/field_matrix";
inline constexpr const char* kPhaseResidual = "/frames/phase_residual_rad";
inline constexpr const char* kCoilCurrent = "/frames/coil_current_a";
inline constexpr const char* kReferenceDistance = "/frames/reference_distance_m";
// The full relative pose (metrack 0.2; absent in older files): where the
// rig's element phases are absolute, NaN elsewhere.
inline constexpr const char* kPosePosition = "/frames/pose_position_m";  // f64 [F, P, 3]
inline constexpr const char* kPoseRotation = "/frames/pose_rotation";    // f64 [F, P, 3, 3]
inline constexpr const char* kAttrReasonCodes = "codes";

inline constexpr const char* kEventsGroup = "/events";
inline constexpr const char* kEventTime = "/events/time_s";
inline constexpr const char* kEventLabel = "/events/label";

// Event labels are fixed-length strings because variable-length data lives in
// the global heap, which HDF5 1.10 does not update SWMR-safely. Longer labels
// are cut at a UTF-8 character boundary.
inline constexpr std::size_t kEventLabelBytes = 128;

// Chunking. Raw: about 0.1 s of samples per chunk (4800 at 48 kHz); periodic
// flushes write raw samples in whole chunks only (session_writer.cpp).
// Frames: 32 frames (0.34 s at 93.75 Hz). Every flush writes the partial last
// chunk of each per-frame dataset, and HDF5 rewrites a grown chunk elsewhere
// without reusing the old block: with 128-frame chunks, 0.5 s flushes made the
// per-frame data 2.4x its unflushed size, with 32 it is 1.35x, at the same
// compression. Events are rare.
inline constexpr double kRawChunkSeconds = 0.1;
inline constexpr int kFrameChunk = 32;
inline constexpr int kEventChunk = 64;

// Deflate levels (0 = stored uncompressed). Raw samples are noisy floats:
// shuffle + deflate saved only ~20 % of their size but cost nearly 10 % of a
// core on the writer thread, on the lab PC beside the rig; so they are stored
// as they are, with fletcher32 only
// (docs/dev/decisions/0003-raw-samples-uncompressed.md). Per-frame data is small and compresses
// well.
inline constexpr int kRawDeflateLevel = 0;
inline constexpr int kFrameDeflateLevel = 4;

}  // namespace metrack::io::session
