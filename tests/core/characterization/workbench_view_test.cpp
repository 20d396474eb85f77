// The workbench's curves (core/characterization/workbench_view.h) against
// closed forms: a known complex transfer function in, its dB and degrees out;
// thinning keeps the band's first bin and at most max_points; the model curve
// of an element peaks at S at fc and falls to S*10^(G/20) far away.
#include "core/characterization/workbench_view.h"

#include <cmath>
#include <complex>

#include <gtest/gtest.h>

namespace metrack::characterization {
namespace {

dsp::TransferEstimate ramp(std::size_t bins, double bin_hz) {
  dsp::TransferEstimate t;
  t.bin_hz = bin_hz;
  for (std::size_t k = 0; k < bins; ++k) {
    const double f = k * bin_hz;
    t.frequency_hz.push_back(f);
    t.h_v_per_t.push_back(std::polar(1e4 * (1.0 + f / 1e4), 1e-4 * f));  // |H| and phase known
    t.coherence.push_back(0.5);
    t.asd_y_v_per_rthz.push_back(2.0);
    t.asd_v_t_per_rthz.push_back(3.0);
  }
  return t;
}

TEST(TransferCurves, DbAndDegreesOfTheBandOnly) {
  const dsp::TransferEstimate t = ramp(40001, 0.25);  // 0..10 kHz
  const TransferCurves c = transfer_curves(t, 7000.0, 7100.0, 100000);
  ASSERT_EQ(c.frequency_hz.size(), 401u);  // 7000, 7000.25, ..., 7100
  EXPECT_DOUBLE_EQ(c.frequency_hz.front(), 7000.0);
  EXPECT_DOUBLE_EQ(c.frequency_hz.back(), 7100.0);
  for (std::size_t k = 0; k < c.frequency_hz.size(); ++k) {
    const double f = c.frequency_hz[k];
    EXPECT_NEAR(c.magnitude_db[k], 20.0 * std::log10(1e4 * (1.0 + f / 1e4)), 1e-9);
    EXPECT_NEAR(c.phase_deg[k], 1e-4 * f * 180.0 / M_PI, 1e-9);
  }
  EXPECT_DOUBLE_EQ(c.coherence[7], 0.5);
  EXPECT_DOUBLE_EQ(c.me_asd_v_per_rthz[7], 2.0);
  EXPECT_DOUBLE_EQ(c.reference_asd_t_per_rthz[7], 3.0);
  EXPECT_TRUE(c.reference_asd_v_per_rthz.empty());
  EXPECT_DOUBLE_EQ(transfer_curves(t, 7000.0, 7100.0, 100000, 2e4).reference_asd_v_per_rthz[7],
                   6e4);  // 3 T/sqrt(Hz) x 20000 V/T
  EXPECT_TRUE(transfer_curves(t, 20000.0, 21000.0).frequency_hz.empty());
}

TEST(TransferCurves, ThinsToAtMostMaxPoints) {
  const dsp::TransferEstimate t = ramp(40001, 0.25);
  const TransferCurves c = transfer_curves(t, 6000.0, 9000.0, 1000);  // 12001 bins
  EXPECT_LE(c.frequency_hz.size(), 1000u);
  EXPECT_GE(c.frequency_hz.size(), 900u);
  EXPECT_DOUBLE_EQ(c.frequency_hz.front(), 6000.0);
}

TEST(ElementLevel, PeaksAtSensitivityAndFallsToG) {
  Element e;
  e.center_frequency_hz = 7500.0;
  e.bandwidth_hz = 10.0;
  e.gain_db = -40.0;
  e.sensitivity_v_per_t = 1e5;
  const std::vector<double> f = {7500.0, 2000.0, 20000.0};
  const std::vector<double> db = element_level_db(e, 48000.0, f);
  EXPECT_NEAR(db[0], 100.0, 1e-6);        // 20 log10 1e5
  EXPECT_NEAR(db[1], 100.0 - 40.0, 0.5);  // far below: G
  EXPECT_NEAR(db[2], 100.0 - 40.0, 0.5);
  // Relative to a new fit's peak of 2e5 V/T: dB re 2e5 V/T (-6.02 dB at fc).
  const std::vector<double> rel = element_level_db(e, 48000.0, f, 2e5);
  for (std::size_t k = 0; k < f.size(); ++k)
    EXPECT_NEAR(rel[k], db[k] - 20.0 * std::log10(2e5), 1e-9);
  const auto change = element_change(e, 7503.0, 1.1e5);
  ASSERT_TRUE(change.has_value());
  EXPECT_DOUBLE_EQ(change->fc_shift_hz, 3.0);
  EXPECT_DOUBLE_EQ(change->sensitivity_ratio, 1.1);
  EXPECT_FALSE(element_change(Element{}, 7500.0, 1e5).has_value());
}

}  // namespace
}  // namespace metrack::characterization
