#include "core/dsp/sensor_model.h"

#include "core/dsp/peak_filter.h"
#include "core/units.h"

namespace metrack::dsp {

namespace {
PeakFilterParams params(const SensorResponse& s, double gain_db) {
  return {s.center_frequency_hz, s.bandwidth_hz, gain_db, s.sample_rate_hz};
}
}  // namespace

BiquadCoefficients sensor_model(const SensorResponse& s) {
  // Resonance as a boost of |G| scaled down by |G|: 0 dB at fc.
  return peak_filter(params(s, -s.gain_db)).scaled(db_to_amplitude(s.gain_db));
}

BiquadCoefficients equalizer(const SensorResponse& s) {
  return peak_filter(params(s, s.gain_db)).scaled(db_to_amplitude(-s.gain_db));
}

double sensor_model_magnitude(const SensorResponse& s, double frequency_hz) {
  return db_to_amplitude(s.gain_db) * peak_filter_magnitude(params(s, -s.gain_db), frequency_hz);
}

}  // namespace metrack::dsp
