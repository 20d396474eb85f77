// Writes the valid seeds of fuzz_characterization_session (a tool for
// tests/fuzz/make_seeds.sh, not a test): small characterization sessions as
// the writer makes them, one finished with results, one closed without.
//   fuzz_seed_characterization_session OUT_DIR
#include <cmath>
#include <complex>
#include <cstdio>
#include <string>
#include <vector>

#include "core/dsp/welch.h"
#include "io/session_h5/characterization_session.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s OUT_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  metrack::io::CharacterizationSetup setup;
  setup.element = "S1-Y";
  setup.source = "seed";
  setup.reference_sensitivity_v_per_t = 2e4;
  setup.noise_rms_v = 0.1;
  setup.start_utc = "2026-12-16T00:00:00.000Z";
  std::vector<float> raw(2 * 2400);
  for (std::size_t i = 0; i < 2400; ++i) {
    raw[2 * i] = static_cast<float>(0.1 * std::sin(0.98 * static_cast<double>(i)));
    raw[2 * i + 1] = static_cast<float>(0.05 * std::sin(0.98 * static_cast<double>(i) + 0.3));
  }
  metrack::dsp::TransferEstimate t;
  t.sample_rate_hz = 48000.0;
  t.bin_hz = 93.75;
  t.segments = 4;
  for (int k = 0; k < 257; ++k) {
    t.frequency_hz.push_back(93.75 * k);
    t.h_v_per_t.push_back(std::polar(1e5 / (1.0 + k), 0.01 * k));
    t.asd_ratio_v_per_t.push_back(1e5 / (1.0 + k));
    t.coherence.push_back(0.99);
    t.asd_y_v_per_rthz.push_back(1e-4);
    t.asd_v_t_per_rthz.push_back(1e-8);
  }
  {
    metrack::io::CharacterizationSessionWriter w(dir + "/finished.h5", setup);
    w.append(raw.data(), 2400);
    w.finish(
        t,
        R"({"center_frequency_hz": 7665.9, "bandwidth_hz": 10.6, "gain_db": -39.8, "sensitivity_v_per_t": 167870})",
        "fitted");
  }
  {
    metrack::io::CharacterizationSessionWriter w(dir + "/no-results.h5", setup);
    w.append(raw.data(), 1200);
    w.close("stopped before a fit");
  }
  std::printf("wrote %s/finished.h5, %s/no-results.h5\n", dir.c_str(), dir.c_str());
  return 0;
}
