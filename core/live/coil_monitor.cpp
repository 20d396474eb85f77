#include "core/live/coil_monitor.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace metrack::live {

const char* to_string(CoilState s) {
  switch (s) {
    case CoilState::kLearning:
      return "learning nominal";
    case CoilState::kOk:
      return "ok";
    case CoilState::kOffBand:
      return "off band";
    case CoilState::kSilent:
      return "open or silent";
  }
  return "?";
}

CoilMonitor::CoilMonitor(const Rig& rig, CoilMonitorOptions options)
    : rig_(rig), options_(options) {
  learn_frames_ = std::max(
      1, static_cast<int>(std::lround(options_.learn_s * rig_.sample_rate_hz / rig_.frame_size)));
  reset();
}

void CoilMonitor::reset() {
  readings_.assign(static_cast<std::size_t>(rig_.coil_count()), CoilReading{});
  for (auto& r : readings_)
    r.nominal_rms_a = r.deviation = std::numeric_limits<double>::quiet_NaN();
  coils_.assign(readings_.size(), Coil{});
  for (auto& c : coils_) c.learning.reserve(static_cast<std::size_t>(learn_frames_));
}

std::string CoilMonitor::coil_name(int coil) const {
  const auto& a = rig_.actuators[static_cast<std::size_t>(coil / 3)];
  return a.name + "." + a.coils[static_cast<std::size_t>(coil % 3)].axis;
}

double CoilMonitor::carrier_hz(int coil) const {
  return rig_.actuators[static_cast<std::size_t>(coil / 3)]
      .coils[static_cast<std::size_t>(coil % 3)]
      .frequency_hz;
}

void CoilMonitor::push(const FrameResult& r) {
  if (!r.window_full) return;
  for (std::size_t j = 0; j < readings_.size() && j < r.coil_current_a.size(); ++j) {
    CoilReading& out = readings_[j];
    Coil& c = coils_[j];
    const double rms = std::abs(r.coil_current_a[j]) / std::sqrt(2.0);
    out.rms_a = std::isfinite(rms) ? rms : 0.0;
    const bool carrying = out.rms_a >= options_.min_current_a;
    if (std::isnan(out.nominal_rms_a) && carrying) {
      c.learning.push_back(out.rms_a);
      if (static_cast<int>(c.learning.size()) >= learn_frames_) {
        auto mid = c.learning.begin() + static_cast<std::ptrdiff_t>(c.learning.size() / 2);
        std::nth_element(c.learning.begin(), mid, c.learning.end());
        out.nominal_rms_a = *mid;
        c.learning.clear();
      }
    }
    out.deviation = std::isnan(out.nominal_rms_a) ? std::numeric_limits<double>::quiet_NaN()
                                                  : out.rms_a / out.nominal_rms_a - 1.0;
    CoilState now = CoilState::kOk;
    if (!carrying)
      now = CoilState::kSilent;
    else if (std::isnan(out.nominal_rms_a))
      now = CoilState::kLearning;
    else if (std::abs(out.deviation) > options_.band_fraction)
      now = CoilState::kOffBand;
    // Debounce: a state holds once it was seen on consecutive frames.
    if (now == c.pending) {
      ++c.pending_frames;
    } else {
      c.pending = now;
      c.pending_frames = 1;
    }
    if (c.pending_frames >= options_.debounce_frames || now == CoilState::kLearning)
      out.state = now;
  }
}

std::string CoilMonitor::describe(int coil) const {
  const CoilReading& r = reading(coil);
  char buf[160];
  switch (r.state) {
    case CoilState::kSilent:
      std::snprintf(buf, sizeof buf, "%s open or silent: %.1f mA (< %.0f mA)",
                    coil_name(coil).c_str(), 1e3 * r.rms_a, 1e3 * options_.min_current_a);
      break;
    case CoilState::kOffBand:
      std::snprintf(buf, sizeof buf, "%s off band: %.1f mA, nominal %.1f mA (%+.1f %%)",
                    coil_name(coil).c_str(), 1e3 * r.rms_a, 1e3 * r.nominal_rms_a,
                    100.0 * r.deviation);
      break;
    case CoilState::kLearning:
      std::snprintf(buf, sizeof buf, "%s %.1f mA (learning nominal)", coil_name(coil).c_str(),
                    1e3 * r.rms_a);
      break;
    case CoilState::kOk:
      std::snprintf(buf, sizeof buf, "%s ok: %.1f mA, nominal %.1f mA (%+.1f %%)",
                    coil_name(coil).c_str(), 1e3 * r.rms_a, 1e3 * r.nominal_rms_a,
                    100.0 * r.deviation);
      break;
  }
  return buf;
}

}  // namespace metrack::live
