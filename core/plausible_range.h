#pragma once
// The plausible range of every physical quantity metrack reads from a file or
// an option: one table, so that every reader (rig.json, calibration JSON, TSV,
// audio headers, sessions, calibration sets, command-line options) refuses the
// same values with the same words. A value outside its range is not hardware
// anyone has: accepting it would not fail, it would give wrong numbers with
// exit 0 (a bandwidth of 1e-300 Hz moves distances by 32 cm). The table is
// quoted in docs/user/formats/formats.md ("Plausible ranges"), and a test checks that the
// document lists every row with these bounds.
//
// Ranges are closed intervals [min, max]; `min_exclusive` makes the lower
// bound open (a distance of exactly 0 m is not a measurement). Non-finite
// values are always outside.
#include <span>
#include <string>
#include <string_view>

namespace metrack {

struct PlausibleRange {
  std::string_view key;   // the quantity's name as files and docs spell it
  std::string_view unit;  // "Hz", "m", ... ("" for a plain number)
  double min;
  double max;
  bool min_exclusive;
  std::string_view why;  // one line: where the bounds come from
};

namespace range {
// Acquisition constants.
inline constexpr PlausibleRange kSampleRateHz{
    "sample_rate_hz", "Hz", 8000.0, 384000.0, false,
    "audio interfaces run at 8-384 kHz; the carriers need more than 15.4 kHz"};
inline constexpr PlausibleRange kFrameSize{
    "frame_size", "samples", 16.0, 8192.0, false,
    "below 16 samples the per-frame work dominates; above 8192 the frame rate drops under 6 Hz"};
inline constexpr PlausibleRange kFullScaleV{
    "full_scale_v", "V", 1e-3, 100.0, false,
    "interface inputs and outputs span millivolts to line level and beyond, not kilovolts"};
inline constexpr PlausibleRange kShuntOhm{
    "shunt_ohm", "ohm", 1e-4, 1e4, false, "current-sense resistors from 0.1 mOhm to 10 kOhm"};
// Coils.
inline constexpr PlausibleRange kCarrierFrequencyHz{
    "frequency_hz", "Hz", 1.0, 192000.0, false,
    "a carrier must also lie below the Nyquist frequency of the rig's sample rate"};
inline constexpr PlausibleRange kCoilMomentPerAmpereM2{
    "moment_per_ampere_m2", "m^2", 1e-6, 100.0, false,
    "turns x area of a body-worn coil: 1 mm^2 x 1 turn to 1 m^2 x 100 turns"};
inline constexpr PlausibleRange kDriveRmsV{
    "drive_rms_v", "V", 0.0, 100.0, false, "a drive level an audio output can give"};
// Sensor elements.
inline constexpr PlausibleRange kCenterFrequencyHz{
    "center_frequency_hz", "Hz", 10.0, 192000.0, false,
    "mechanical resonances of ME sensors lie from tens of Hz to ultrasound"};
inline constexpr PlausibleRange kBandwidthHz{
    "bandwidth_hz", "Hz", 0.01, 20000.0, false, "a -3 dB width from Q = 1e6 to a broadband element"};
inline constexpr PlausibleRange kGainDb{
    "gain_db", "dB", -120.0, 0.0, false,
    "level far from resonance relative to the peak; a 120 dB equalizer boost amplifies noise 1e6x"};
inline constexpr PlausibleRange kSensitivityVPerT{
    "sensitivity_v_per_t", "V/T", 1e-3, 1e9, false,
    "from an induction pick-up to the best ME resonators (about 1e6 V/T)"};
inline constexpr PlausibleRange kPhaseDeg{
    "phase_deg", "deg", -720.0, 720.0, false,
    "a phase is defined modulo 360 deg; two turns either way allow unwrapped values"};
// Calibration.
inline constexpr PlausibleRange kCalibrationWeight{
    "weight", "", -1e3, 1e3, false,
    "the 27 weights correct a field matrix near the identity; beyond 1e3 they are not a correction"};
// Geometry and time.
inline constexpr PlausibleRange kDistanceM{
    "distance_m", "m", 0.0, 10.0, true,
    "a body-worn rig measures centimetres to a few metres; 0 m is not a measurement"};
inline constexpr PlausibleRange kPositionM{
    "position_m", "m", -1000.0, 1000.0, false,
    "a motion-capture coordinate: a lab or a field a kilometre across, not millimetres "
    "misread as metres"};
inline constexpr PlausibleRange kTimeS{
    "time_s", "s", -1e10, 1e10, false,
    "session times from 0; mocap clocks may count Unix seconds (about 1.8e9)"};
inline constexpr PlausibleRange kDurationS{"duration_s", "s", 0.0, 7.0 * 86400.0, true,
                                           "a recording of up to a week"};
// Gait parameters and their normative bands (resources/normative/*.json).
inline constexpr PlausibleRange kStrideTimeS{
    "stride_time_s", "s", 0.3, 4.0, false,
    "a running stride lasts about 0.7 s, the slowest assisted walking a few seconds"};
inline constexpr PlausibleRange kCadenceStepsPerMin{
    "cadence_steps_per_min", "steps/min", 20.0, 300.0, false,
    "120 / stride time over the stride times above, rounded outwards"};
inline constexpr PlausibleRange kStrideTimeCvPercent{
    "stride_time_cv_percent", "%", 0.0, 100.0, false,
    "an SD as large as the mean is no stride rhythm any more"};
inline constexpr PlausibleRange kKneeFlexionDeg{
    "knee_flexion_deg", "deg", -45.0, 160.0, false,
    "hyperextension to full flexion of the human knee, with room for an offset"};
}  // namespace range

// Every row above, in order (for the documentation test and for listings).
std::span<const PlausibleRange> plausible_ranges();

// True when value is finite and inside r.
bool in_range(const PlausibleRange& r, double value);

// "[8000, 384000] Hz", "(0, 10] m": the interval as messages and docs print it.
std::string describe_range(const PlausibleRange& r);

// Returns value when in_range; otherwise throws metrack::Error
//   "<where>: <value> is outside the plausible range of <key>, [min, max] unit (<why>)"
// where `where` names the file and key path, e.g. "rig.json: sensors[0].elements[1].bandwidth_hz".
double check_range(const PlausibleRange& r, double value, const std::string& where);

}  // namespace metrack
