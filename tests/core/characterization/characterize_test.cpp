// The characterization front end on simulated recordings: bad inputs give
// errors that name the problem; the simulator is deterministic and its truth
// is consistent.
#include "core/characterization/characterize.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/dsp/resonator.h"
#include "core/error.h"
#include "core/sim/characterization_sim.h"
#include "core/units.h"

namespace metrack::characterization {
namespace {

std::vector<float> render(sim::CharacterizationSim& s, double seconds) {
  std::vector<float> buf(2 * static_cast<std::size_t>(seconds * 48000.0));
  s.render(buf.data(), buf.size() / 2);
  return buf;
}

CharacterizerConfig config_for(const sim::CharacterizationScenario& sc) {
  CharacterizerConfig c;
  c.reference_sensitivity_v_per_t = sc.reference_sensitivity_v_per_t;
  c.sensor_full_scale_v = sc.sensor_full_scale_v;
  c.reference_full_scale_v = sc.reference_full_scale_v;
  return c;
}

// Runs the front end and returns the error message ("" when none).
std::string error_of(const CharacterizerConfig& c, const std::vector<float>& frames) {
  try {
    Characterizer ch(c);
    ch.push_interleaved(frames.data(), frames.size() / 2, 2, 0, 1);
    ch.finish();
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

bool contains(const std::string& s, const std::string& what) {
  return s.find(what) != std::string::npos;
}

TEST(Characterizer, ShortSimulatedSweepSucceeds) {
  sim::CharacterizationScenario sc;  // S0-X defaults
  sim::CharacterizationSim s(sc);
  const std::vector<float> frames = render(s, 12.0);  // 5 segments
  Characterizer ch(config_for(sc));
  ch.push_interleaved(frames.data(), frames.size() / 2, 2, 0, 1);
  const CharacterizationResult r = ch.finish();
  EXPECT_EQ(r.transfer.segments, 5u);
  EXPECT_NEAR(r.fit.response.center_frequency_hz, s.truth().peak_frequency_hz, 0.3);
  EXPECT_EQ(r.fit.carrier_phase_rad.size(), 6u);
  // The reference channel reads the coil field: field_rms * S_ref volts.
  EXPECT_NEAR(r.reference_rms_v, s.truth().field_rms_t * sc.reference_sensitivity_v_per_t,
              0.03 * r.reference_rms_v);
}

TEST(Characterizer, SilentReference) {
  sim::CharacterizationScenario sc;
  sim::CharacterizationSim s(sc);
  std::vector<float> frames = render(s, 12.0);
  for (std::size_t i = 1; i < frames.size(); i += 2) frames[i] = 0.0f;
  const std::string msg = error_of(config_for(sc), frames);
  EXPECT_TRUE(contains(msg, "reference channel is silent")) << msg;
  // Digital zero has no level in dBFS: it is said in words, not "-6000.0 dBFS".
  EXPECT_TRUE(contains(msg, "silence (digital zero)")) << msg;
  EXPECT_FALSE(contains(msg, "dBFS")) << msg;
}

TEST(Characterizer, AQuietReferenceIsGivenInDbfs) {
  sim::CharacterizationScenario sc;
  sim::CharacterizationSim s(sc);
  std::vector<float> frames = render(s, 12.0);
  for (std::size_t i = 1; i < frames.size(); i += 2) frames[i] = (i / 2) % 2 ? 1e-7f : -1e-7f;
  const std::string msg = error_of(config_for(sc), frames);
  EXPECT_TRUE(contains(msg, "reference channel is silent (RMS -140.0 dBFS)")) << msg;
}

TEST(Characterizer, ClippedReference) {
  sim::CharacterizationScenario sc;
  sc.reference_full_scale_v = 0.2;  // ~2 sigma of the reference signal
  sim::CharacterizationSim s(sc);
  const std::vector<float> frames = render(s, 12.0);
  EXPECT_GT(s.clipped_samples(1), 0u);
  EXPECT_TRUE(contains(error_of(config_for(sc), frames), "reference channel is clipped"));
}

TEST(Characterizer, ClippedSensor) {
  sim::CharacterizationScenario sc;
  sc.sensor_full_scale_v = 0.05;
  sim::CharacterizationSim s(sc);
  const std::vector<float> frames = render(s, 12.0);
  EXPECT_GT(s.clipped_samples(0), 0u);
  EXPECT_TRUE(contains(error_of(config_for(sc), frames), "ME sensor channel is clipped"));
}

TEST(Characterizer, SweepTooShortForTheResolution) {
  sim::CharacterizationScenario sc;
  sim::CharacterizationSim s(sc);
  const std::vector<float> frames = render(s, 9.0);  // 3 segments of 4 s at 50 %
  const std::string msg = error_of(config_for(sc), frames);
  EXPECT_TRUE(contains(msg, "sweep too short")) << msg;
  EXPECT_TRUE(contains(msg, "3 Welch segment")) << msg;
}

TEST(Characterizer, NoResonanceInRange) {
  sim::CharacterizationScenario sc;
  sc.element = {8200.0, 10.0, -40.0, 48000.0};
  sim::CharacterizationSim s(sc);
  const std::vector<float> frames = render(s, 12.0);
  const std::string msg = error_of(config_for(sc), frames);
  EXPECT_TRUE(contains(msg, "no resonance inside 7300.0 Hz to 7900.0 Hz")) << msg;
}

TEST(Characterizer, NonPositiveReferenceSensitivity) {
  for (const double s : {0.0, -2e4}) {
    CharacterizerConfig c;
    c.reference_sensitivity_v_per_t = s;
    try {
      Characterizer ch(c);
      FAIL() << "no error for " << s;
    } catch (const Error& e) {
      EXPECT_TRUE(contains(e.what(), "reference sensitivity")) << e.what();
    }
  }
}

TEST(Characterizer, ChannelsAreChecked) {
  CharacterizerConfig c;
  c.reference_sensitivity_v_per_t = 2e4;
  Characterizer ch(c);
  const float frame[2] = {0.0f, 0.0f};
  EXPECT_THROW(ch.push_interleaved(frame, 1, 2, 0, 0), Error);
  EXPECT_THROW(ch.push_interleaved(frame, 1, 2, 0, 2), Error);
}

TEST(CharacterizationSim, DeterministicPerSeed) {
  sim::CharacterizationScenario sc;
  sc.seed = 7;
  sim::CharacterizationSim a(sc), b(sc);
  EXPECT_EQ(render(a, 0.5), render(b, 0.5));
  sc.seed = 8;
  sim::CharacterizationSim c(sc);
  sim::CharacterizationSim a2(sim::CharacterizationScenario{.seed = 7});
  EXPECT_NE(render(a2, 0.5), render(c, 0.5));
}

TEST(CharacterizationSim, TruthIsThePhysicalResonatorPeak) {
  sim::CharacterizationScenario sc;
  sc.element = {7600.0, 9.0, -45.0, 48000.0};
  sc.sensitivity_v_per_t = 1e5;
  const sim::CharacterizationSim s(sc);
  const sim::CharacterizationTruth& t = s.truth();
  // A maximum of |H|, near fc, about 0 dB, with the resonator's -90 deg there.
  const double peak = std::abs(t.transfer_v_per_t(t.peak_frequency_hz));
  EXPECT_GT(peak, std::abs(t.transfer_v_per_t(t.peak_frequency_hz - 0.05)));
  EXPECT_GT(peak, std::abs(t.transfer_v_per_t(t.peak_frequency_hz + 0.05)));
  EXPECT_NEAR(t.peak_frequency_hz, 7600.0, 0.5);
  EXPECT_NEAR(peak, t.peak_sensitivity_v_per_t, 1e-9 * peak);
  // At resonance H = g (V0 - j (V0 - 1) eps)(-j) (dsp/resonator.h), V0 = 10^(45/20).
  const double v0 = std::pow(10.0, 45.0 / 20.0);
  const std::complex<double> at_fc = std::complex<double>(v0, -(v0 - 1.0) * dsp::kDisplacementShare) *
                                     std::complex<double>(0.0, -1.0) / v0;
  EXPECT_NEAR(t.peak_sensitivity_v_per_t / 1e5, std::abs(at_fc), 0.02);
  EXPECT_NEAR(rad_to_deg(std::arg(t.transfer_v_per_t(7600.0))), rad_to_deg(std::arg(at_fc)), 2.0);
}

}  // namespace
}  // namespace metrack::characterization
