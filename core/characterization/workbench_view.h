#pragma once
// What the characterization workbench draws, computed here so that ui/ does
// no DSP: the live spectra and transfer function in a band, thinned to what a
// plot can show, and an element's model curve for overlays (the previous
// characterization of the same element, from the rig).
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "core/characterization/sensor_fit.h"
#include "core/dsp/sensor_model.h"
#include "core/dsp/welch.h"
#include "core/rig.h"

namespace metrack::characterization {

struct TransferCurves {
  std::vector<double> frequency_hz;
  std::vector<double> me_asd_v_per_rthz;         // ME channel
  std::vector<double> reference_asd_t_per_rthz;  // the reference's field
  std::vector<double> reference_asd_v_per_rthz;  // the reference channel (field x sensitivity)
  std::vector<double> magnitude_db;              // 20 log10 |H1| re 1 V/T
  std::vector<double> phase_deg;                 // angle of H1, -180..180
  std::vector<double> coherence;                 // 0..1
};

// The bins in [low_hz, high_hz]; with more than max_points of them, every
// k-th bin so that at most max_points remain (a plot is a few hundred pixels
// wide; min/max decimation would hide the averaging noise it must show).
// reference_sensitivity_v_per_t converts the reference's field back to its
// channel's volts (0: reference_asd_v_per_rthz left empty).
TransferCurves transfer_curves(const dsp::TransferEstimate& transfer, double low_hz, double high_hz,
                               std::size_t max_points = 3000,
                               double reference_sensitivity_v_per_t = 0.0);

// 20 log10 of the peak model at each frequency with S applied (dB re 1 V/T):
// the element as a rig file describes it, to overlay on a measured |H|.
// With relative_to_v_per_t > 0, in dB re that level instead (e.g. a new fit's
// peak, to overlay on Figure 3's curves, which are dB re the measured peak).
std::vector<double> element_level_db(const Element& element, double sample_rate_hz,
                                     std::span<const double> frequency_hz,
                                     double relative_to_v_per_t = 0.0);

// Figure 3's residual: the refined model minus the measured level over the
// fit band, dB (the fit's measured curve and refined_db, bin by bin).
std::vector<double> fit_residual_db(const SensorFit& fit);

// How a re-characterized element moved against what the rig held.
struct ElementChange {
  double fc_shift_hz = 0.0;        // new - previous
  double sensitivity_ratio = 1.0;  // new / previous
};
std::optional<ElementChange> element_change(const Element& previous, double center_frequency_hz,
                                            double sensitivity_v_per_t);

}  // namespace metrack::characterization
