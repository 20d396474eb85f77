#pragma once
// When has a noise sweep averaged long enough? The normalized random error of
// the H1 estimate's magnitude after n averages at coherence g2 (J. S. Bendat,
// A. G. Piersol, Random Data, 4th ed., eq. 9.73; ISO 7626-2 Annex A uses the
// same criterion):
//     eps = sqrt((1 - g2) / (2 n g2)).
// The characterization workbench calls a measurement *ready* when eps is
// below 5 % at every bin of the fit band (7.4-7.7 kHz), the band the fit
// scores, and shows the worst bin's eps as its progress.
//
// n is the number of Welch segments averaged. With 50 % overlap of Hann
// windows neighbouring segments are slightly correlated, so this n is the
// optimistic count; ISO 7626-2 counts averages the same way.
#include <cstddef>

#include "core/dsp/welch.h"

namespace metrack::characterization {

// eps for one bin. 0 for g2 = 1; infinite for g2 <= 0 or n = 0.
double transfer_random_error(double coherence, std::size_t averages);

struct AveragingProgress {
  std::size_t averages = 0;
  double band_low_hz = 7400.0, band_high_hz = 7700.0;
  double worst_error = 0.0;     // max eps over the band's bins
  double worst_error_hz = 0.0;  // where
  double resonance_hz = 0.0;    // the band's largest |H1|
  double error_at_resonance = 0.0;
  double coherence_at_resonance = 0.0;
  double min_coherence = 0.0;  // over the band
  double mean_coherence = 0.0;
  bool ready = false;  // worst_error < ready_error
};

// Throws metrack::Error when the band holds no bin of the estimate.
AveragingProgress averaging_progress(const dsp::TransferEstimate& transfer,
                                     double band_low_hz = 7400.0, double band_high_hz = 7700.0,
                                     double ready_error = 0.05);

}  // namespace metrack::characterization
