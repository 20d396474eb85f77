#pragma once
// Whether a sensor characterization may be written into a rig (once, a
// failed fit went into a rig in place, coherence 0.11, 7.8 dB error, G
// -146 dB, S 4.7e8 V/T). The gates a lab engineer applies before trusting a
// fit, each with the figure it saw and the limit:
//  - coherence over the fit band: below it the ME channel does not follow the
//    Helmholtz field (a loose cable, the wrong channel, the coil off);
//  - the refined model's mean |dB error| over 7.4-7.7 kHz;
//  - a plausible off-resonance level G and a finite, positive sensitivity;
//  - against the element the rig already holds: its resonance and its
//    sensitivity must not move far (a sweep of another element written under
//    this element's name, e.g. S1-Y as S3-Z, 47 Hz away).
// Pure: the CLI and the GUI's workbench show the same verdict.
#include <optional>
#include <string>
#include <vector>

#include "core/characterization/sensor_fit.h"
#include "core/rig.h"

namespace metrack::characterization {

struct QualityLimits {
  double min_mean_coherence = 0.9;
  double max_error_db = 1.0;
  double min_gain_db = -80.0;
  double max_gain_db = -6.0;
  // A re-characterized element: fc moves with temperature and bias by a few
  // hertz, far less than the 20-50 Hz between the elements of Table A1.
  double max_fc_shift_hz = 10.0;
  double max_sensitivity_ratio = 2.0;
};

struct QualityVerdict {
  std::vector<std::string> problems;  // empty = the fit may be written
  bool passed() const { return problems.empty(); }
};

// `previous`: the element the rig holds under that name, if any.
QualityVerdict assess_fit(const SensorFit& fit, const std::optional<Element>& previous,
                          const std::string& element_name, const QualityLimits& limits = {});

}  // namespace metrack::characterization
