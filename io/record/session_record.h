#pragma once
// SessionRecordTarget: the engine's RecordTarget that writes an HDF5 session
// (io/session_h5). Turns each FrameResult into a FrameRecord row and hands
// raw samples, events and the end reason on to the SessionWriter.
//
// Lifecycle: construct [control thread, before Engine::start()]: checks that
// the file does not exist and its folder does (throws metrack::Error) -> the
// engine's writer thread owns it: the first write() creates the file with the
// channel count the device really delivers (an audio interface tells it only
// once opened), then write()/add_event()/poll() per frame, close(reason) once
// (creates an empty session if no frame ever came, so a device that failed at
// once still leaves a file that says why) -> destructor (the writer closes
// with "aborted" if nobody did).
//
// If the file cannot be created (another program created a file of that name
// between the check and the first frame), the target writes nothing, never
// touches that file and tries no more: created() is false and
// create_error() says why.
//
// Every frame gets a row, also the first L/hop ones whose window is still
// filling (distance NaN, reason kWindowFilling), so a session of D seconds
// holds D x fs / frame_size rows and row k ends at sample (k + 1) x frame_size.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "core/rig.h"
#include "io/engine/record_target.h"
#include "io/session_h5/session_types.h"
#include "io/session_h5/session_writer.h"

namespace metrack::io {

struct SessionRecordOptions {
  bool raw = true;                  // record /raw/samples
  // Store every channel the device delivers; default: the device's channels
  // 0 .. rig.required_input_channels() - 1 only (stored_input_channels).
  bool all_channels = false;
  std::string calibration_json;     // the applied calibration's text, stored verbatim
  std::string estimator = "paper";  // of the per-frame results (EngineOptions::precise)
  std::optional<SessionStimulus> stimulus;  // what drove the coils (/stimulus), if known
  SessionMetadata metadata;
  SessionWriter::Options writer;
};

// The layout a session of this rig and channel count has.
SessionLayout session_layout(const Rig& rig, int input_channels, bool raw);

// The device channels a session stores (docs/user/formats/session-format.md,
// "Which channels"): with all_channels every one the device delivers, else
// channels 0 .. rig.required_input_channels() - 1 (every channel the rig
// reads; a channel below the rig's highest that the rig does not name is
// stored too). Column k of /raw/samples is always device input k, so the
// session's rig (verbatim) and every reader need no channel map.
int stored_input_channels(const Rig& rig, int device_channels, bool all_channels);
// The raw samples' data rate of that many channels, MB/s (1e6 bytes, float32).
double raw_data_rate_mb_per_s(const Rig& rig, int stored_channels);

class SessionRecordTarget final : public RecordTarget {
 public:
  // input_channels_hint: the layout of a session that never got a frame.
  SessionRecordTarget(const std::string& path, const Rig& rig, int input_channels_hint,
                      SessionRecordOptions options = {});
  ~SessionRecordTarget() override;

  void write(const float* raw, int frames, int channels, const FrameResult& result,
             const std::vector<double>& reference_m) override;
  void add_event(double time_s, const std::string& label) override;
  bool poll(std::string& why_not) override;
  void device_health(const DeviceHealth& health, std::int64_t dropped_frames) override;
  void close(const std::string& end_reason) override;

  // Writer-thread figures, read after the engine stopped (or, for the status
  // bar, approximately while it runs: plain loads of counters).
  const std::string& path() const { return path_; }
  std::int64_t frames_written() const { return writer_ ? writer_->frames_written() : 0; }
  std::uint64_t bytes_on_disk() const { return writer_ ? writer_->bytes_on_disk() : 0; }
  // After close(): what the file holds, read back from it (SessionReader):
  // its frame rows, and whether it says it was closed cleanly (an end reason,
  // no recovery needed). A write error (a full disk) rolls the file back to
  // its last complete flush, so frames_in_file() can be below
  // frames_written(); such a file still closes cleanly with that reason.
  // Before close() (or if the file cannot be read back): 0 and false.
  std::int64_t frames_in_file() const { return frames_in_file_; }
  bool closed_cleanly() const { return closed_ok_; }
  // Whether this target created its file (false: it wrote nothing to any file).
  bool created() const { return writer_ != nullptr; }
  const std::string& create_error() const { return create_error_; }
  std::string close_error() const {
    if (!read_back_error_.empty()) return read_back_error_;
    return writer_ ? writer_->close_error() : std::string();
  }
  const std::string& end_reason() const { return end_reason_; }

 private:
  void create(int input_channels);
  void create_writer(int input_channels);

  std::string path_;
  Rig rig_;
  int channels_hint_ = 0;
  SessionRecordOptions options_;
  std::unique_ptr<SessionWriter> writer_;
  std::vector<std::pair<double, std::string>> pending_events_;
  std::optional<SessionDeviceStats> device_stats_;
  std::string end_reason_;
  std::string create_error_;  // why the file could not be created
  std::int64_t frames_in_file_ = 0;
  std::string read_back_error_;
  int pairs_ = 0;
  bool raw_ = true;
  bool closed_ok_ = false;
  // Row scratch, sized once.
  std::vector<double> distance_m_, field_, residual_rad_, reference_m_, pose_position_m_,
      pose_rotation_;
  std::vector<std::uint8_t> reason_;
  int stored_channels_ = 0;          // columns of /raw/samples (fixed at the first frame)
  std::vector<float> stored_frame_;  // a frame's stored columns, when fewer than delivered
};

}  // namespace metrack::io
