#include "core/characterization/sensor_fit.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <complex>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <utility>

#include "core/dsp/biquad.h"
#include "core/error.h"
#include "core/units.h"

namespace metrack::characterization {

namespace {

constexpr double kTenLog10Two = 3.0102999566398120;  // 10 log10(2): dB per octave of power

std::string hz(double f) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f Hz", f);
  return buf;
}

// Per-bin terms that do not depend on the candidate (the closed form of
// docs/dev/architecture.md#sensor-model-and-equalizer):
// |H_s|^2 = g^2 (Delta^2 + V0^2 beta^2 sin^2 W) / (Delta^2 + beta^2 sin^2 W),
// Delta = cos W - cos Wc, beta = tan(pi fb/fs), g = 10^(G/20), V0 = 1/g.
struct BinTable {
  double fs = 48000.0;
  std::vector<double> cos_w, sin2_w, level_db;
};

BinTable make_table(const MeasuredCurve& c) {
  BinTable t;
  t.fs = c.sample_rate_hz;
  const std::size_t n = c.frequency_hz.size();
  t.cos_w.resize(n);
  t.sin2_w.resize(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double w = kTwoPi * c.frequency_hz[k] / c.sample_rate_hz;
    t.cos_w[k] = std::cos(w);
    t.sin2_w[k] = std::sin(w) * std::sin(w);
  }
  t.level_db = c.level_db;
  return t;
}

// Model level in dB at one bin. A positive G (never produced by the sweep) is
// the cut branch of the peak filter, as dsp::sensor_model_magnitude has it.
double model_db(double cos_w, double sin2_w, double cos_wc, double beta2, double gain_db) {
  const double d = cos_w - cos_wc;
  const double d2 = d * d;
  const double b = beta2 * sin2_w;
  if (gain_db <= 0.0) {
    const double v2 = std::pow(10.0, -gain_db / 10.0);
    return gain_db + 10.0 * std::log10((d2 + v2 * b) / (d2 + b));
  }
  const double v2 = std::pow(10.0, gain_db / 10.0);
  return gain_db - 10.0 * std::log10((d2 + v2 * b) / (d2 + b));
}

double exact_cost(const BinTable& t, double fc_hz, double fb_hz, double gain_db) {
  const std::size_t n = t.level_db.size();
  const double cos_wc = std::cos(kTwoPi * fc_hz / t.fs);
  const double beta = std::tan(kPi * fb_hz / t.fs);
  const double beta2 = beta * beta;
  double sum = 0.0;
  for (std::size_t k = 0; k < n; ++k)
    sum += std::abs(t.level_db[k] - model_db(t.cos_w[k], t.sin2_w[k], cos_wc, beta2, gain_db));
  return sum / static_cast<double>(n);
}

// ---- Fast single-precision dB for the sweep ---------------------------------
// offset + 10 log10(x) for a positive normal float x. x = 2^e m with the
// mantissa m reduced to [1/sqrt2, sqrt2) by integer arithmetic on the bits, and
// log2(m) = u P(u), u = m - 1, P of degree 4 (degree 5 overall) fitted at
// Chebyshev nodes with Lawson reweighting toward minimax. Measured maximum
// |error| of log2 in float arithmetic over 2^-60..2^20: 1.53e-5, i.e. 4.6e-5 dB.
// Everything is branch-free integer/FMA arithmetic, so `omp simd` loops vectorize.
constexpr float kA1 = 1.44257800709f * static_cast<float>(kTenLog10Two);
constexpr float kA2 = -0.720241803743f * static_cast<float>(kTenLog10Two);
constexpr float kA3 = 0.486686176298f * static_cast<float>(kTenLog10Two);
constexpr float kA4 = -0.394575347207f * static_cast<float>(kTenLog10Two);
constexpr float kA5 = 0.252660096087f * static_cast<float>(kTenLog10Two);
constexpr float kDbPerOctave = static_cast<float>(kTenLog10Two);

inline float fast_db(float x, float offset) {
  const std::int32_t bits = std::bit_cast<std::int32_t>(x);
  const std::int32_t e = (bits - 0x3f3504f3) >> 23;  // 0x3f3504f3 = bits of 1/sqrt(2)
  const float m =
      std::bit_cast<float>(bits - static_cast<std::int32_t>(static_cast<std::uint32_t>(e) << 23));
  const float u = m - 1.0f;
  float q = kA5;
  q = std::fma(q, u, kA4);
  q = std::fma(q, u, kA3);
  q = std::fma(q, u, kA2);
  q = std::fma(q, u, kA1);
  return std::fma(u, q, std::fma(static_cast<float>(e), kDbPerOctave, offset));
}

struct Candidate {
  float fast_cost;
  int i, j, k;
};

}  // namespace

double fit_cost_db(const MeasuredCurve& curve, const dsp::SensorResponse& s) {
  if (curve.level_db.empty()) throw Error("fit cost: the measured curve has no bins");
  return exact_cost(make_table(curve), s.center_frequency_hz, s.bandwidth_hz, s.gain_db);
}

int SweepGrid::fc_steps() const {
  return static_cast<int>(std::floor(fc_half_range_hz / fc_step_hz + 1e-9));
}
int SweepGrid::fb_steps() const {
  return static_cast<int>(std::floor(fb_half_range_hz / fb_step_hz + 1e-9));
}
int SweepGrid::gain_count() const {
  return static_cast<int>(std::floor(gain_range_db / gain_step_db + 1e-9)) + 1;
}

SweepResult exhaustive_sweep(const MeasuredCurve& curve, const SweepGrid& grid) {
  const std::size_t n = curve.level_db.size();
  if (n == 0) throw Error("sweep: the measured curve has no bins in the fit band");
  if (!(grid.fc_step_hz > 0.0 && grid.fb_step_hz > 0.0 && grid.gain_step_db > 0.0))
    throw Error("sweep: grid steps must be positive");
  const BinTable table = make_table(curve);
  const double fs = curve.sample_rate_hz;
  const int nfc = grid.fc_steps(), nfb = grid.fb_steps(), ng = grid.gain_count();

  // Candidate-independent and fc-only terms, precomputed (the closed-form magnitude).
  std::vector<float> sin2(n), level(n), d2(n), b(n), t(n);
  for (std::size_t k = 0; k < n; ++k) {
    sin2[k] = static_cast<float>(table.sin2_w[k]);
    level[k] = static_cast<float>(table.level_db[k]);
  }
  std::vector<float> gains(ng), v2(ng);
  for (int k = 0; k < ng; ++k) {
    gains[k] = static_cast<float>(grid.gain(k));
    v2[k] = static_cast<float>(std::pow(10.0, -grid.gain(k) / 10.0));
  }

  // Error bound of a fast score against the exact one (dB): per bin, two fast
  // logs (<= 4.6e-5 dB each) plus float rounding of the operands and of the
  // dB values (magnitudes up to ~150 dB: ~1e-5 dB per rounding, a handful of
  // roundings), together < 2e-4 dB; the float sum of n terms adds at most
  // n * eps_f * (mean |error|). Scores within `margin` (10x that bound at the
  // running minimum) of the fast minimum are re-scored exactly: the exact
  // optimum is always among them.
  const double per_bin_bound = 2e-4;
  const double eps_f = std::numeric_limits<float>::epsilon();
  auto margin_at = [&](double cost) {
    return 10.0 * (per_bin_bound + static_cast<double>(n) * eps_f * cost);
  };

  const float* const pd2 = d2.data();
  const float* const pb = b.data();
  const float* const pt = t.data();
  const int ni = static_cast<int>(n);
  const float inv_n = 1.0f / static_cast<float>(n);
  float best_fast = std::numeric_limits<float>::infinity();
  float threshold = best_fast;
  std::vector<Candidate> near;
  std::size_t evaluated = 0;

  for (int i = -nfc; i <= nfc; ++i) {
    const double cos_wc = std::cos(kTwoPi * grid.fc(i) / fs);
    for (std::size_t k = 0; k < n; ++k) {
      const double d = table.cos_w[k] - cos_wc;  // in double: Delta is a small difference
      d2[k] = static_cast<float>(d * d);
    }
    for (int j = -nfb; j <= nfb; ++j) {
      const double fb = grid.fb(j);
      if (!(fb > 1e-9)) continue;  // the paper's grid skips non-positive widths
      const double beta = std::tan(kPi * fb / fs);
      const float beta2 = static_cast<float>(beta * beta);
      // t = measured dB + 10 log10(denominator): shared by all gains.
#pragma omp simd
      for (int k = 0; k < ni; ++k) {
        const float bk = beta2 * sin2[k];
        b[k] = bk;
        t[k] = fast_db(d2[k] + bk, level[k]);
      }
      for (int g = 0; g < ng; ++g) {
        const float v2g = v2[g];
        const float gain = gains[g];
        float sum = 0.0f;
        // |measured - model| = |t - (G + 10 log10(Delta^2 + V0^2 b))|.
#pragma omp simd reduction(+ : sum)
        for (int k = 0; k < ni; ++k)
          sum += std::fabs(pt[k] - fast_db(std::fma(v2g, pb[k], pd2[k]), gain));
        const float cost = sum * inv_n;
        ++evaluated;
        if (cost <= threshold) {
          near.push_back({cost, i, j, g});
          if (cost < best_fast) {
            best_fast = cost;
            threshold = static_cast<float>(best_fast + margin_at(best_fast));
            if (near.size() > 4096) {
              std::erase_if(near, [&](const Candidate& c) { return c.fast_cost > threshold; });
            }
          }
        }
      }
    }
  }
  if (evaluated == 0) throw Error("sweep: no candidate with a positive bandwidth");

  SweepResult r;
  r.candidates = evaluated;
  double best_exact = std::numeric_limits<double>::infinity();
  for (const Candidate& c : near) {
    if (c.fast_cost > threshold) continue;
    ++r.rechecked;
    const double cost = exact_cost(table, grid.fc(c.i), grid.fb(c.j), grid.gain(c.k));
    if (cost < best_exact) {  // strict: the first in sweep order wins a tie
      best_exact = cost;
      r.best = {grid.fc(c.i), grid.fb(c.j), grid.gain(c.k), fs};
      r.on_grid_edge = std::abs(c.i) == nfc || std::abs(c.j) == nfb || c.k == 0 || c.k == ng - 1 ||
                       !(grid.fb(c.j - 1) > 1e-9);  // or the narrowest width
    }
  }
  r.cost_db = best_exact;
  return r;
}

namespace {

// Nelder-Mead (coefficients 1, 2, 1/2, 1/2; Lagarias et al., SIAM J. Optim.
// 9(1), 1998) in any dimension; returns the best vertex found.
template <typename Cost>
std::vector<double> nelder_mead(Cost&& cost, std::vector<double> start,
                                const std::vector<double>& step, int max_iterations) {
  const std::size_t dim = start.size();
  std::vector<std::vector<double>> x(dim + 1, start);
  std::vector<double> f(dim + 1);
  for (std::size_t d = 0; d < dim; ++d) x[d + 1][d] += step[d];
  for (std::size_t v = 0; v <= dim; ++v) f[v] = cost(x[v]);
  std::vector<std::size_t> o(dim + 1);
  std::vector<double> centroid(dim), trial(dim);
  for (int iter = 0; iter < max_iterations; ++iter) {
    for (std::size_t v = 0; v <= dim; ++v) o[v] = v;
    std::sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return f[a] < f[b]; });
    const std::size_t lo = o[0], hi = o[dim], second = o[dim - 1];
    double size = 0.0;
    for (std::size_t v = 1; v <= dim; ++v)
      for (std::size_t d = 0; d < dim; ++d) size = std::max(size, std::abs(x[o[v]][d] - x[lo][d]));
    if (f[hi] - f[lo] < 1e-12 && size < 1e-7) break;
    std::fill(centroid.begin(), centroid.end(), 0.0);
    for (std::size_t v = 0; v < dim; ++v)
      for (std::size_t d = 0; d < dim; ++d) centroid[d] += x[o[v]][d] / static_cast<double>(dim);
    auto along = [&](double t) {
      for (std::size_t d = 0; d < dim; ++d) trial[d] = centroid[d] + t * (x[hi][d] - centroid[d]);
      return trial;
    };
    const std::vector<double> xr = along(-1.0);
    const double fr = cost(xr);
    if (fr < f[lo]) {
      const std::vector<double> xe = along(-2.0);
      const double fe = cost(xe);
      x[hi] = fe < fr ? xe : xr;
      f[hi] = std::min(fe, fr);
    } else if (fr < f[second]) {
      x[hi] = xr;
      f[hi] = fr;
    } else {
      const bool outside = fr < f[hi];
      const std::vector<double> xc = along(outside ? -0.5 : 0.5);
      const double fc = cost(xc);
      if (fc < (outside ? fr : f[hi])) {
        x[hi] = xc;
        f[hi] = fc;
      } else {
        for (std::size_t v = 1; v <= dim; ++v) {
          for (std::size_t d = 0; d < dim; ++d)
            x[o[v]][d] = x[lo][d] + 0.5 * (x[o[v]][d] - x[lo][d]);
          f[o[v]] = cost(x[o[v]]);
        }
      }
    }
  }
  const std::size_t best =
      static_cast<std::size_t>(std::min_element(f.begin(), f.end()) - f.begin());
  return x[best];
}

}  // namespace

dsp::SensorResponse refine_fit(const MeasuredCurve& curve, const dsp::SensorResponse& start,
                               const RefineOptions& options) {
  const BinTable table = make_table(curve);
  const bool pin_center = options.pin_center;
  const double fc_pinned = start.center_frequency_hz;
  // p = (fb, G) with fc pinned, else (fc, fb, G).
  auto unpack = [&](const std::vector<double>& p) {
    return pin_center ? std::array<double, 3>{fc_pinned, p[0], p[1]}
                      : std::array<double, 3>{p[0], p[1], p[2]};
  };
  auto cost = [&](const std::vector<double>& p) {
    const auto q = unpack(p);
    if (!(q[1] > 1e-6) || !(q[2] < 0.0) || q[2] < options.min_gain_db || q[2] > options.max_gain_db)
      return std::numeric_limits<double>::infinity();
    return exact_cost(table, q[0], q[1], q[2]);
  };
  std::vector<double> best = pin_center ? std::vector<double>{start.bandwidth_hz, start.gain_db}
                                        : std::vector<double>{start.center_frequency_hz,
                                                              start.bandwidth_hz, start.gain_db};
  double best_cost = cost(best);
  // Restarted once from the best point with a smaller simplex: the L1 cost
  // has kinks where single bins change sign, on which a simplex can stall.
  for (const double scale : {1.0, 0.2}) {
    std::vector<double> step =
        pin_center ? std::vector<double>{0.05, 0.5} : std::vector<double>{0.05, 0.05, 0.5};
    for (double& s : step) s *= scale;
    const std::vector<double> x = nelder_mead(cost, best, step, 600);
    const double c = cost(x);
    if (c < best_cost) {
      best_cost = c;
      best = x;
    }
  }
  const auto q = unpack(best);
  return {q[0], q[1], q[2], start.sample_rate_hz};
}

BandpassFit bandpass_fit(std::span<const double> frequency_hz, std::span<const double> magnitude,
                         const FitConfig& config) {
  const std::size_t n = frequency_hz.size();
  if (n < 3 || magnitude.size() != n) throw Error("band-pass fit: spectrum too short");
  auto db = [&](std::size_t k) {
    return 20.0 * std::log10(std::max(magnitude[k], std::numeric_limits<double>::min()));
  };
  // Search range as bin indices (clamped to the spectrum, away from its ends).
  std::size_t lo = n, hi = 0;
  for (std::size_t k = 1; k + 1 < n; ++k)
    if (frequency_hz[k] >= config.search_low_hz && frequency_hz[k] <= config.search_high_hz) {
      lo = std::min(lo, k);
      hi = std::max(hi, k);
    }
  if (lo >= hi) throw Error("no resonance search range inside the measured spectrum");
  std::size_t peak = lo;
  for (std::size_t k = lo; k <= hi; ++k)
    if (magnitude[k] > magnitude[peak]) peak = k;
  std::vector<double> levels;
  for (std::size_t k = lo; k <= hi; ++k) levels.push_back(db(k));
  std::nth_element(levels.begin(), levels.begin() + levels.size() / 2, levels.end());
  const double median_db = levels[levels.size() / 2];
  const double peak_db = db(peak);
  const std::string range = hz(config.resonance_low_hz) + " to " + hz(config.resonance_high_hz);
  if (!(magnitude[peak] > 0.0) || peak_db - median_db < config.min_prominence_db) {
    char buf[160];
    std::snprintf(buf, sizeof buf,
                  ": the largest response (at %.1f Hz) stands only %.1f dB above the median",
                  frequency_hz[peak], peak_db - median_db);
    throw Error("no resonance inside " + range + buf);
  }
  if (frequency_hz[peak] < config.resonance_low_hz || frequency_hz[peak] > config.resonance_high_hz)
    throw Error("no resonance inside " + range + ": the response peaks at " +
                hz(frequency_hz[peak]));

  BandpassFit r;
  r.peak_frequency_hz = frequency_hz[peak];
  const double df = frequency_hz[peak + 1] - frequency_hz[peak];

  // -3 dB (half power) crossings below `ref_db`, interpolated linearly in dB
  // between bins, searched outwards from bin `from`.
  auto crossings = [&](double ref_db, std::size_t from) {
    const double thr = ref_db - kTenLog10Two;
    std::size_t k = from;
    while (k > lo && db(k) > thr) --k;
    if (db(k) > thr) throw Error("band-pass fit: no lower -3 dB point inside the search range");
    const double lower = frequency_hz[k] + (thr - db(k)) / (db(k + 1) - db(k)) * df;
    k = from;
    while (k < hi && db(k) > thr) ++k;
    if (db(k) > thr) throw Error("band-pass fit: no upper -3 dB point inside the search range");
    const double upper = frequency_hz[k] - (thr - db(k)) / (db(k - 1) - db(k)) * df;
    return std::pair{lower, upper};
  };

  // The peak: a least-squares parabola (in dB, where a resonance's top is
  // close to one) over the bins within half a bandwidth of it, re-centred on
  // its own vertex. Over ~4 fb/df bins this averages the per-bin estimation
  // noise that makes the largest bin, or a three-bin parabola, wander by
  // tenths of a hertz (the top is flat: 0.04 dB at 0.5 Hz off a 10 Hz wide peak).
  auto [lower0, upper0] = crossings(peak_db, peak);
  const double half = 0.5 * (upper0 - lower0);
  // y = c0 + c1 x + c2 x^2 over the bins within `width` of `at`.
  auto parabola = [&](double at, double width, double c[3]) {
    double sx[5] = {0, 0, 0, 0, 0}, t[3] = {0, 0, 0};
    int used = 0;
    for (std::size_t k = lo; k <= hi; ++k) {
      const double x = frequency_hz[k] - at;
      if (std::abs(x) > std::max(width, 1.5 * df)) continue;
      const double y = db(k);
      double xp = 1.0;
      for (int p = 0; p < 5; ++p) {
        sx[p] += xp;
        if (p < 3) t[p] += xp * y;
        xp *= x;
      }
      ++used;
    }
    if (used < 3) return false;
    // Normal equations, Cramer's rule (3x3, well conditioned for centred x).
    const double m[3][3] = {{sx[0], sx[1], sx[2]}, {sx[1], sx[2], sx[3]}, {sx[2], sx[3], sx[4]}};
    auto det3 = [](const double a[3][3]) {
      return a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1]) -
             a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0]) +
             a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0]);
    };
    const double d = det3(m);
    if (!(std::abs(d) > 0.0)) return false;
    for (int col = 0; col < 3; ++col) {
      double mc[3][3];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) mc[i][j] = j == col ? t[i] : m[i][j];
      c[col] = det3(mc) / d;
    }
    return c[2] < 0.0;  // a maximum
  };
  double centre = frequency_hz[peak];
  for (int pass = 0; pass < 3; ++pass) {
    double c[3];
    if (!parabola(centre, half, c)) break;
    centre += std::clamp(-c[1] / (2.0 * c[2]), -half, half);
  }
  // The level at the vertex from a narrower window: over +-fb/2 the top of a
  // resonance is not quite a parabola (its quartic term would bias c0 by ~0.1
  // dB), over +-fb/6 it is to ~0.01 dB.
  double top_db = peak_db;
  if (double c[3]; parabola(centre, half / 3.0, c)) top_db = c[0];
  r.center_frequency_hz = centre;
  r.peak_db = top_db;
  r.peak_magnitude = std::pow(10.0, top_db / 20.0);
  const auto [lower, upper] = crossings(top_db, peak);
  r.lower_3db_hz = lower;
  r.upper_3db_hz = upper;
  r.bandwidth_hz = upper - lower;

  double min_db = std::numeric_limits<double>::infinity();
  for (std::size_t q = 0; q < n; ++q)
    if (frequency_hz[q] >= config.fit_low_hz && frequency_hz[q] <= config.fit_high_hz)
      min_db = std::min(min_db, db(q) - top_db);
  if (!std::isfinite(min_db)) throw Error("band-pass fit: no bins inside the fit band");
  r.min_level_db = min_db;
  return r;
}

namespace {

std::vector<double> curve_db(const MeasuredCurve& c, const dsp::SensorResponse& s) {
  std::vector<double> out;
  for (const double f : c.frequency_hz)
    out.push_back(20.0 * std::log10(dsp::sensor_model_magnitude(s, f)));
  return out;
}

double median(std::vector<double> v) {
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + m, v.end());
  if (v.size() % 2 == 1) return v[m];
  const double upper = v[m];
  const double lower = *std::max_element(v.begin(), v.begin() + m);
  return 0.5 * (lower + upper);
}

}  // namespace

SensorFit fit_sensor(const TransferEstimate& transfer, const FitConfig& config,
                     std::span<const double> carriers_hz) {
  const std::size_t nb = transfer.frequency_hz.size();
  if (transfer.segments < config.min_segments) {
    char bin[32];  // "0.25 Hz", not std::to_string's "0.250000"
    std::snprintf(bin, sizeof bin, "%g", transfer.bin_hz);
    throw Error("characterization sweep too short: " + std::to_string(transfer.segments) +
                " Welch segment(s), at least " + std::to_string(config.min_segments) +
                " needed at this resolution (" + bin + " Hz bins)");
  }
  if (nb < 3 || transfer.h_v_per_t.size() != nb || transfer.asd_ratio_v_per_t.size() != nb ||
      transfer.coherence.size() != nb || !(transfer.bin_hz > 0.0))
    throw Error("characterization: malformed transfer estimate");
  const double fs = 2.0 * transfer.frequency_hz.back();  // the last bin of a one-sided spectrum

  // The fit band, and a silent reference there (no stimulus reached the
  // reference: the ratio would be 0/0).
  std::vector<std::size_t> band;
  for (std::size_t k = 0; k < nb; ++k)
    if (transfer.frequency_hz[k] >= config.fit_low_hz &&
        transfer.frequency_hz[k] <= config.fit_high_hz)
      band.push_back(k);
  if (band.size() < 8) throw Error("characterization: fewer than 8 bins inside the fit band");
  if (!transfer.asd_v_t_per_rthz.empty()) {
    std::vector<double> ref;
    for (const std::size_t k : band) ref.push_back(transfer.asd_v_t_per_rthz[k]);
    if (!(median(ref) > 0.0))
      throw Error("characterization: the reference channel is silent in the fit band " +
                  hz(config.fit_low_hz) + " to " + hz(config.fit_high_hz));
  }

  std::vector<double> magnitude(nb);
  for (std::size_t k = 0; k < nb; ++k)
    magnitude[k] = config.magnitude == MagnitudeSource::kAsdRatio ? transfer.asd_ratio_v_per_t[k]
                                                                  : std::abs(transfer.h_v_per_t[k]);

  SensorFit out;
  out.segments = transfer.segments;
  out.bandpass_detail = bandpass_fit(transfer.frequency_hz, magnitude, config);
  const BandpassFit& bp = out.bandpass_detail;

  MeasuredCurve& curve = out.measured;
  curve.sample_rate_hz = fs;
  for (const std::size_t k : band) {
    curve.frequency_hz.push_back(transfer.frequency_hz[k]);
    curve.level_db.push_back(20.0 * std::log10(std::max(magnitude[k], 1e-300) / bp.peak_magnitude));
  }
  out.fit_bins = band.size();

  // 1. Band-pass fit.
  out.bandpass.response = {bp.center_frequency_hz, bp.bandwidth_hz, bp.min_level_db, fs};
  out.bandpass.error_db = fit_cost_db(curve, out.bandpass.response);

  // 2. The paper's exhaustive sweep around it.
  SweepGrid grid;
  grid.center_frequency_hz = bp.center_frequency_hz;
  grid.bandwidth_hz = bp.bandwidth_hz;
  grid.gain_db = bp.min_level_db;
  grid.fc_half_range_hz = config.sweep_fc_half_range_hz;
  grid.fc_step_hz = config.sweep_fc_step_hz;
  grid.fb_half_range_hz = config.sweep_fb_half_range_hz;
  grid.fb_step_hz = config.sweep_fb_step_hz;
  grid.gain_range_db = config.sweep_gain_range_db;
  grid.gain_step_db = config.sweep_gain_step_db;
  const SweepResult sweep = exhaustive_sweep(curve, grid);
  out.sweep = {sweep.best, sweep.cost_db};
  out.sweep_candidates = sweep.candidates;
  out.sweep_rechecked = sweep.rechecked;

  // 3. Continuous refinement.
  out.refined = out.sweep;
  if (config.refine) {
    dsp::SensorResponse start = sweep.best;
    if (config.pin_center) start.center_frequency_hz = bp.center_frequency_hz;
    RefineOptions options;
    options.pin_center = config.pin_center;
    // Stay inside the sweep's gain range: below it the model tends to a bare
    // second-order band-pass (G -> -inf) that no physical element is.
    options.min_gain_db = grid.gain(0);
    options.max_gain_db = std::min(grid.gain_db, 0.0);
    out.refined.response = refine_fit(curve, start, options);
    out.refined.error_db = fit_cost_db(curve, out.refined.response);
  }
  out.response = out.refined.response;
  const dsp::SensorResponse& s = out.response;

  // Overall level: the L1-optimal dB offset (median residual) between |H| and
  // the fitted shape, over many bins, so S is not one noisy bin.
  std::vector<double> residual;
  for (std::size_t k = 0; k < nb; ++k) {
    const double f = transfer.frequency_hz[k];
    const bool use = config.level_fit == LevelFit::kFitBand
                         ? (f >= config.fit_low_hz && f <= config.fit_high_hz)
                         : std::abs(f - s.center_frequency_hz) <=
                               config.level_half_width_bandwidths * s.bandwidth_hz;
    if (use && magnitude[k] > 0.0)
      residual.push_back(20.0 * std::log10(magnitude[k]) -
                         20.0 * std::log10(dsp::sensor_model_magnitude(s, f)));
  }
  if (residual.empty()) {
    // Say where the level was looked for and what would give it bins there.
    char where[160];
    if (config.level_fit == LevelFit::kFitBand)
      std::snprintf(where, sizeof where, "between %.1f and %.1f Hz", config.fit_low_hz,
                    config.fit_high_hz);
    else
      std::snprintf(where, sizeof where, "within +-%.3g Hz of fc = %.1f Hz (%.3g x fb = %.2f Hz)",
                    config.level_half_width_bandwidths * s.bandwidth_hz, s.center_frequency_hz,
                    config.level_half_width_bandwidths, s.bandwidth_hz);
    char bins[96];
    std::snprintf(bins, sizeof bins, "the spectra's bins are %.3g Hz apart", transfer.bin_hz);
    throw Error(std::string("characterization: no bins to fit the sensitivity level ") + where +
                ": " + bins +
                " and none there has a measured response; use a longer Welch segment (finer bins: "
                "1 / segment, e.g. 4 s for 0.25 Hz), or, if the ME channel heard nothing near its "
                "resonance, check its input channel and raise the Helmholtz noise level");
  }
  const double level_db = median(residual);
  out.sensitivity_v_per_t = std::pow(10.0, level_db / 20.0);
  double level_err = 0.0;
  for (const double r : residual) level_err += std::abs(r - level_db);
  out.level_error_db = level_err / static_cast<double>(residual.size());

  out.bandpass_db = curve_db(curve, out.bandpass.response);
  out.sweep_db = curve_db(curve, out.sweep.response);
  out.refined_db = curve_db(curve, out.refined.response);
  double max_err = 0.0, sq = 0.0, coh_sum = 0.0, coh_min = 1.0;
  for (std::size_t q = 0; q < band.size(); ++q) {
    const double e =
        20.0 * std::log10(std::max(magnitude[band[q]], 1e-300)) - (level_db + out.refined_db[q]);
    max_err = std::max(max_err, std::abs(e));
    sq += e * e;
    coh_sum += transfer.coherence[band[q]];
    coh_min = std::min(coh_min, transfer.coherence[band[q]]);
  }
  out.max_abs_error_db = max_err;
  out.rms_error_db = std::sqrt(sq / static_cast<double>(band.size()));
  out.mean_coherence = coh_sum / static_cast<double>(band.size());
  out.min_coherence = coh_min;

  // Residual phase at each carrier after the fitted equalizer: H * Eq is
  // smooth there (the resonance is divided out), so fit a straight line to it
  // over a few bins around the carrier and take its value at the carrier.
  const dsp::BiquadCoefficients eq = dsp::equalizer(s);
  for (const double fk : carriers_hz) {
    std::complex<double> sz{}, sxz{};
    double sx = 0.0, sxx = 0.0, coh = 0.0;
    int count = 0;
    for (std::size_t k = 0; k < nb; ++k) {
      const double x = transfer.frequency_hz[k] - fk;
      if (std::abs(x) > config.phase_half_width_hz + 1e-9) continue;
      const std::complex<double> z =
          transfer.h_v_per_t[k] * eq.response(kTwoPi * transfer.frequency_hz[k] / fs);
      sz += z;
      sxz += x * z;
      sx += x;
      sxx += x * x;
      coh += transfer.coherence[k];
      ++count;
    }
    if (count == 0)
      throw Error("characterization: carrier " + hz(fk) + " lies outside the measured spectrum");
    const double det = count * sxx - sx * sx;
    const std::complex<double> at =
        count > 1 && det > 0.0 ? (sxx * sz - sx * sxz) / det : sz / static_cast<double>(count);
    out.carrier_hz.push_back(fk);
    out.carrier_phase_rad.push_back(std::arg(at));
    out.carrier_residual_db.push_back(20.0 * std::log10(std::abs(at) / out.sensitivity_v_per_t));
    out.carrier_coherence.push_back(coh / count);
  }

  char buf[200];
  if (out.refined.error_db > 1.0) {
    std::snprintf(buf, sizeof buf,
                  "the peak model fits poorly: mean error %.2f dB over %.0f-%.0f Hz",
                  out.refined.error_db, config.fit_low_hz, config.fit_high_hz);
    out.warnings.emplace_back(buf);
  }
  if (sweep.on_grid_edge) {
    std::snprintf(
        buf, sizeof buf,
        "the sweep optimum (fc %.1f Hz, fb %.1f Hz, G %.0f dB) lies on the edge of its grid",
        sweep.best.center_frequency_hz, sweep.best.bandwidth_hz, sweep.best.gain_db);
    out.warnings.emplace_back(buf);
  }
  if (out.mean_coherence < 0.9) {
    std::snprintf(buf, sizeof buf,
                  "low coherence %.2f in the fit band: noise, interference or a nonlinear sensor",
                  out.mean_coherence);
    out.warnings.emplace_back(buf);
  }
  for (std::size_t k = 0; k < out.carrier_hz.size(); ++k)
    if (std::abs(out.carrier_residual_db[k]) > 1.0) {
      std::snprintf(buf, sizeof buf, "the equalized response is %+.1f dB off flat at %.1f Hz",
                    out.carrier_residual_db[k], out.carrier_hz[k]);
      out.warnings.emplace_back(buf);
    }
  return out;
}

}  // namespace metrack::characterization
