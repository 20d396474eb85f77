#pragma once
// The wiring check (`metrack check-wiring`, the studio's Check wiring button;
// docs/user/real-rig.md#4-check-the-wiring, docs/dev/decisions/0034-the-wiring-check.md): a
// recording with nothing playing (every input's noise floor), then one short tone on each coil's
// output in turn, at its carrier and a safe level, while every input records; the verdicts are
// core/wiring/wiring_check.h's.
//
// On an audio interface (PortAudio) each step opens the device with a rig of one coil - the one
// played - so that only that output carries a tone and every other output is written with
// silence; every input channel the device has is recorded. On the simulated rig (the test
// double) every coil's current but the played one's is scaled to zero; the simulator runs as
// fast as the check takes its samples, so that its result is the same every run for a seed.
//
// One thread (the caller's); the device's thread only copies samples into memory reserved before
// each step. Progress per step; a stop request ends the check at the next step (result
// `cancelled`, no report).
#include <string>
#include <vector>

#include "core/rig.h"
#include "core/wiring/wiring_check.h"
#include "io/acquisition/source.h"
#include "io/device/device.h"
#include "io/jobs/job.h"

namespace metrack::io {

struct CheckWiringOptions {
  // kSimulated (its own rig unless rig_path is given) or kAudioInterface (rig_path required).
  SourceOptions source;
  double tone_s = 0.4;        // the part of each step that is analysed
  double level_dbfs = -20.0;  // the tone's peak; never louder than the coil's own drive
  // Audio interface: input recorded before the tone counts, for the output latency and the
  // fade-in (the loudest-window rule finds the tone wherever it starts).
  double lead_s = 0.35;
  // Sensor elements that hear no coil are reported but not counted as disagreements (the coils'
  // cabling checked before the sensors are mounted; a loopback cable test).
  bool coils_only = false;
  wiring::Thresholds thresholds;
};

struct CheckWiringResult {
  std::string device;  // "sim", "portaudio:pulse"
  std::string rig_path;
  Rig rig;
  DeviceInfo info;
  wiring::WiringPlan plan;
  wiring::WiringReport report;
  std::vector<double> tone_dbfs;  // per output of the plan: the level played (sim: its drive)
  bool cancelled = false;
  bool agrees() const { return !cancelled && report.agrees(); }
};

// Throws metrack::Error naming the problem (no rig for an audio interface, a channel the device
// lacks, a device that failed or delivered nothing in time, a replay as the source).
CheckWiringResult check_wiring(const CheckWiringOptions& options, const JobContext& job);

// The report as JSON (docs/user/formats/wiring-report.md): what the CLI's --json prints and
// --out writes, and what `metrack devices --wiring` reads back.
std::string wiring_report_json(const CheckWiringResult& result);

// The rig's input channels a wiring report names silent (digital zero) or noise only, as
// "input 9 (S3.x): silent (digital zero)" lines; throws metrack::Error naming the file and key
// for a file that is no wiring report.
std::vector<std::string> silent_channels_in_report(const std::string& path);

}  // namespace metrack::io
