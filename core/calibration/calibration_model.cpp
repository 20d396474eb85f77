#include "core/calibration/calibration_model.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstdint>
#include <string>

#include "core/error.h"

namespace metrack::calibration {

namespace {

// Samples per stack chunk of the Jacobian passes: 12 rows of kChunk doubles (24 KB) stay
// in L1.
constexpr std::size_t kChunk = 256;
// Samples per early-exit check in LineCost (the check is a branch per block).
constexpr std::size_t kLineBlock = 2048;
// Samples per block of the quadratic-form passes: the block's 9 theta rows (18 KB) stay
// in L1 between the cost loop and the gradient loop.
constexpr std::size_t kFormBlock = 256;

const double kDistanceScale = std::pow(kPhiNormSquared, 1.0 / 6.0);  // (3/2)^(1/6), eq. 7

// Range in which the float-based first guess of inv_sixth_root is valid (normal floats,
// with margin). s = sum ||W_k theta~_k||^2 ~ 1/r^6: 1e-36..1e36 spans r from 1e-6 m to
// 1e6 m. Outside it (or for s <= 0, NaN) the chunk falls back to std::pow.
constexpr double kMinSum = 1e-36;
constexpr double kMaxSum = 1e36;

// s^(-1/6) to round-off (< 1 ulp measured over s = 1e-36..1e36). First guess from the
// float's exponent bits (bits(x^p) ~ p bits(x) + (1 - p) bits(1); at most 3.3 % off).
// Then two corrections y <- y (1 - h)^(-1/6) with h = 1 - s y^6, the binomial series cut
// after h^4 and after h^3: relative error 3.3e-2 -> 2e-5 -> below round-off. Plain
// arithmetic, so `omp simd` loops vectorize it (std::pow does not); fewer operations than
// four Newton steps, and this is the innermost loop of the paper's line search.
inline double inv_sixth_root(double s) {
  constexpr float kMagic = static_cast<float>(7.0 / 6.0 * 8388608.0 * (127.0 - 0.0450466));
  constexpr double c1 = 1.0 / 6.0;  // (1 - h)^(-1/6) = 1 + c1 h + c2 h^2 + ...
  constexpr double c2 = 7.0 / 72.0;
  constexpr double c3 = 91.0 / 1296.0;
  constexpr double c4 = 1729.0 / 31104.0;
  const float s_f = static_cast<float>(s);
  const float bits = static_cast<float>(std::bit_cast<std::int32_t>(s_f));
  double y = std::bit_cast<float>(static_cast<std::int32_t>(kMagic - bits * (1.0f / 6.0f)));
  {
    const double y3 = y * y * y;
    const double h = 1.0 - s * y3 * y3;
    y += y * (h * (c1 + h * (c2 + h * (c3 + h * c4))));
  }
  {
    const double y3 = y * y * y;
    const double h = 1.0 - s * y3 * y3;
    y += y * (h * (c1 + h * (c2 + h * c3)));
  }
  return y;
}

inline bool sum_in_range(double s) {
  return s >= kMinSum && s <= kMaxSum;
}
// The same test as a 0/1 double: a double reduction with `&` (no branch) is what GCC
// vectorizes; an int count or `&&` makes it give up on the whole loop.
inline double out_of_range_flag(double s) {
  return (s >= kMinSum) & (s <= kMaxSum) ? 0.0 : 1.0;
}

// Exact fallback for samples outside the fast root's range: inf for s = 0, NaN for NaN.
inline double inv_sixth_root_slow(double s) {
  return std::pow(s, -1.0 / 6.0);
}

// Quadratic-form view of the model, used by the passes that run once per line-search
// trial or per descent iteration. With M_k = W_k^T W_k,
//   ||W_k theta~_k||^2 = theta~_k^T M_k theta~_k,
// a form in the six products (t0^2, t1^2, t2^2, t0 t1, t0 t2, t1 t2) of coil k's column
// t = theta~_k. The same products give the gradient without forming u_k:
//   dc/dW_k = (2/N) W_k S_k,  S_k = sum_n rho_n f_n t t^T,  f_n = -r^_n / (3 s_n)
// (from dr^/dw_j = f u_k[r] t_c and u_k = W_k t): 27 multiply-adds for s and 27 for the
// sums per sample, with nothing stored per sample but f (u_k would be 9 more stores and
// loads, and 9 more multiply-adds for s).
// Coefficients per coil k, 6 each: M00, M11, M22, 2 M01, 2 M02, 2 M12 of sym(L_k^T R_k).
using FormCoefficients = std::array<double, 18>;

FormCoefficients form_coefficients(const PairWeights& left, const PairWeights& right,
                                   double scale) {
  FormCoefficients q{};
  for (int k = 0; k < 3; ++k) {
    double m[3][3] = {};
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int r = 0; r < 3; ++r) m[i][j] += left[9 * k + 3 * r + i] * right[9 * k + 3 * r + j];
    double* qk = q.data() + 6 * k;
    qk[0] = scale * m[0][0];
    qk[1] = scale * m[1][1];
    qk[2] = scale * m[2][2];
    qk[3] = scale * (m[0][1] + m[1][0]);
    qk[4] = scale * (m[0][2] + m[2][0]);
    qk[5] = scale * (m[1][2] + m[2][1]);
  }
  return q;
}

// t^T M t for one coil from its six coefficients, factored as
// t0 (q0 t0 + q3 t1 + q4 t2) + t1 (q1 t1 + q5 t2) + t2 (q2 t2): 9 multiply(-add)s.
inline double coil_form(const double* q, double t0, double t1, double t2) {
  const double a = q[0] * t0 + q[3] * t1 + q[4] * t2;
  const double b = q[1] * t1 + q[5] * t2;
  const double c = q[2] * t2;
  return t0 * a + t1 * b + t2 * c;
}

// Cost (and with kGradient the 18 sums S_k) over samples [begin, end) by the
// quadratic form. Returns sum rho^2; adds into s_sums[6k + ...] = S_k00, S_k11, S_k22,
// S_k01, S_k02, S_k12. Falls back to std::pow for a block with s out of the fast root's
// range (the same formulas, so both paths agree to round-off elsewhere).
// With kStore, also writes r^ and 1/s per sample to rhat_out[i], inv_s_out[i] (LineCost
// reuses them at the same weights).
template <bool kGradient, bool kStore = false>
double form_block(const double* const t[9], const double* truth, std::size_t begin, std::size_t end,
                  const FormCoefficients& coefficients, double* s_sums, double* rhat_out = nullptr,
                  double* inv_s_out = nullptr) {
  alignas(64) double f_out[kGradient ? kFormBlock : 1];  // rho f per sample
  const double* q = coefficients.data();
  // Row pointers as locals: indexed through t[j][i], GCC emits gathers.
  const double* const tx0 = t[0];
  const double* const tx1 = t[1];
  const double* const tx2 = t[2];
  const double* const ty0 = t[3];
  const double* const ty1 = t[4];
  const double* const ty2 = t[5];
  const double* const tz0 = t[6];
  const double* const tz1 = t[7];
  const double* const tz2 = t[8];
  double sum_sq = 0.0;
  double out_of_range = 0.0;
#pragma omp simd reduction(+ : sum_sq, out_of_range)
  for (std::size_t i = begin; i < end; ++i) {
    const double x0 = tx0[i], x1 = tx1[i], x2 = tx2[i];
    const double y0 = ty0[i], y1 = ty1[i], y2 = ty2[i];
    const double z0 = tz0[i], z1 = tz1[i], z2 = tz2[i];
    const double s =
        coil_form(q, x0, x1, x2) + coil_form(q + 6, y0, y1, y2) + coil_form(q + 12, z0, z1, z2);
    const double y = inv_sixth_root(s);
    const double rho = kDistanceScale * y - truth[i];
    sum_sq += rho * rho;
    out_of_range += out_of_range_flag(s);
    const double y3 = y * y * y;
    if constexpr (kGradient) {
      // rho * (-r^ / (3 s)) with r^ / s = C y^7: no division in the loop.
      f_out[i - begin] = rho * ((-kDistanceScale / 3.0) * (y3 * y3 * y));
    }
    if constexpr (kStore) {
      rhat_out[i] = kDistanceScale * y;
      inv_s_out[i] = y3 * y3;  // 1 / s to a few ulp
    }
  }
  if (out_of_range == 0.0) {
    if constexpr (kGradient) {
      // Second loop for the 18 sums: fused into the first, the accumulators and the
      // root's constants do not fit the register file and spill.
      double gx00 = 0.0, gx11 = 0.0, gx22 = 0.0, gx01 = 0.0, gx02 = 0.0, gx12 = 0.0, gy00 = 0.0,
             gy11 = 0.0, gy22 = 0.0;
      double gy01 = 0.0, gy02 = 0.0, gy12 = 0.0, gz00 = 0.0, gz11 = 0.0, gz22 = 0.0, gz01 = 0.0,
             gz02 = 0.0, gz12 = 0.0;
#pragma omp simd reduction(+ : gx00, gx11, gx22, gx01, gx02, gx12, gy00, gy11, gy22, gy01, gy02, gy12, gz00, gz11, gz22, gz01, gz02, gz12)
      for (std::size_t i = begin; i < end; ++i) {
        const double x0 = tx0[i], x1 = tx1[i], x2 = tx2[i];
        const double y0 = ty0[i], y1 = ty1[i], y2 = ty2[i];
        const double z0 = tz0[i], z1 = tz1[i], z2 = tz2[i];
        const double f = f_out[i - begin];
        const double fx0 = f * x0, fx1 = f * x1, fx2 = f * x2;
        const double fy0 = f * y0, fy1 = f * y1, fy2 = f * y2;
        const double fz0 = f * z0, fz1 = f * z1, fz2 = f * z2;
        gx00 += fx0 * x0;
        gx11 += fx1 * x1;
        gx22 += fx2 * x2;
        gx01 += fx0 * x1;
        gx02 += fx0 * x2;
        gx12 += fx1 * x2;
        gy00 += fy0 * y0;
        gy11 += fy1 * y1;
        gy22 += fy2 * y2;
        gy01 += fy0 * y1;
        gy02 += fy0 * y2;
        gy12 += fy1 * y2;
        gz00 += fz0 * z0;
        gz11 += fz1 * z1;
        gz22 += fz2 * z2;
        gz01 += fz0 * z1;
        gz02 += fz0 * z2;
        gz12 += fz1 * z2;
      }
      s_sums[0] += gx00;
      s_sums[1] += gx11;
      s_sums[2] += gx22;
      s_sums[3] += gx01;
      s_sums[4] += gx02;
      s_sums[5] += gx12;
      s_sums[6] += gy00;
      s_sums[7] += gy11;
      s_sums[8] += gy22;
      s_sums[9] += gy01;
      s_sums[10] += gy02;
      s_sums[11] += gy12;
      s_sums[12] += gz00;
      s_sums[13] += gz11;
      s_sums[14] += gz22;
      s_sums[15] += gz01;
      s_sums[16] += gz02;
      s_sums[17] += gz12;
    }
    return sum_sq;
  }
  // Rare: redo the block sample by sample, exact std::pow where the fast root is invalid.
  sum_sq = 0.0;
  double sums[18] = {};
  for (std::size_t i = begin; i < end; ++i) {
    double v[9];
    for (int j = 0; j < 9; ++j) v[j] = t[j][i];
    const double s = coil_form(q, v[0], v[1], v[2]) + coil_form(q + 6, v[3], v[4], v[5]) +
                     coil_form(q + 12, v[6], v[7], v[8]);
    const double rhat =
        kDistanceScale * (sum_in_range(s) ? inv_sixth_root(s) : inv_sixth_root_slow(s));
    const double rho = rhat - truth[i];
    sum_sq += rho * rho;
    if constexpr (kStore) {
      rhat_out[i] = rhat;
      inv_s_out[i] = 1.0 / s;
    }
    if constexpr (kGradient) {
      const double f = rho * (-rhat / (3.0 * s));
      for (int k = 0; k < 3; ++k) {
        const double* c = v + 3 * k;
        double* out = sums + 6 * k;
        out[0] += f * (c[0] * c[0]);
        out[1] += f * (c[1] * c[1]);
        out[2] += f * (c[2] * c[2]);
        out[3] += f * (c[0] * c[1]);
        out[4] += f * (c[0] * c[2]);
        out[5] += f * (c[1] * c[2]);
      }
    }
  }
  if constexpr (kGradient)
    for (int j = 0; j < 18; ++j) s_sums[j] += sums[j];
  return sum_sq;
}

// One chunk of model evaluations: u_k = W_k theta~_k (eq. 10), s, rho = r^ - r (eq. 12)
// and the Jacobian factor dr^/ds * 2 = -r^ / (3 s), so that
//   dr^/dw_j = factor * u_k[r] * theta~_{ck}   for w_j = (W_k)_{rc}.
struct ChunkScratch {
  alignas(64) double u[9][kChunk];  // row 3k + r = u_k[r]
  alignas(64) double s[kChunk];
  alignas(64) double rho[kChunk];
  alignas(64) double factor[kChunk];
};

// Returns sum rho^2 over the chunk [start, start + len).
double evaluate_chunk(const CalibrationProblem& p, std::size_t start, std::size_t len,
                      const PairWeights& weights, ChunkScratch& out) {
  const double* t[9];
  for (int j = 0; j < 9; ++j) t[j] = p.theta_row(j) + start;
  const double* truth = p.truth_m() + start;
  double w[kWeightCount];
  std::copy(weights.begin(), weights.end(), w);

  double sum_sq = 0.0;
  double out_of_range = 0.0;
#pragma omp simd reduction(+ : sum_sq, out_of_range)
  for (std::size_t i = 0; i < len; ++i) {
    double s = 0.0;
    for (int k = 0; k < 3; ++k) {
      for (int r = 0; r < 3; ++r) {
        const double* wk = w + 9 * k + 3 * r;
        const double u = wk[0] * t[3 * k][i] + wk[1] * t[3 * k + 1][i] + wk[2] * t[3 * k + 2][i];
        out.u[3 * k + r][i] = u;
        s += u * u;
      }
    }
    const double y = inv_sixth_root(s);
    const double y3 = y * y * y;
    const double rho = kDistanceScale * y - truth[i];
    out.s[i] = s;
    out.rho[i] = rho;
    // r^ / s = C s^(-7/6) = C y^7: no division in the loop.
    out.factor[i] = (-kDistanceScale / 3.0) * (y3 * y3 * y);
    sum_sq += rho * rho;
    out_of_range += out_of_range_flag(s);
  }
  if (out_of_range == 0.0) return sum_sq;

  sum_sq = 0.0;
  for (std::size_t i = 0; i < len; ++i) {
    const double s = out.s[i];
    const double rhat =
        kDistanceScale * (sum_in_range(s) ? inv_sixth_root(s) : inv_sixth_root_slow(s));
    out.rho[i] = rhat - truth[i];
    out.factor[i] = -rhat / (3.0 * s);
    sum_sq += out.rho[i] * out.rho[i];
  }
  return sum_sq;
}

}  // namespace

WeightVector to_vector(const PairWeights& w) {
  return Eigen::Map<const WeightVector>(w.data());
}

PairWeights to_weights(const WeightVector& v) {
  PairWeights w{};
  Eigen::Map<WeightVector>(w.data()) = v;
  return w;
}

CalibrationProblem::CalibrationProblem(std::span<const TrainingSample> samples,
                                       double max_distance_m) {
  std::vector<const TrainingSample*> kept;
  kept.reserve(samples.size());
  for (const TrainingSample& sample : samples) {
    const double norm = sample.theta.norm();
    const bool theta_ok = sample.theta.allFinite() && norm > 0.0 && std::isfinite(norm);
    const bool truth_ok = std::isfinite(sample.true_distance_m) && sample.true_distance_m > 0.0;
    if (!theta_ok || !truth_ok) {
      ++skipped_;
    } else if (sample.true_distance_m > max_distance_m) {
      ++excluded_;
    } else {
      kept.push_back(&sample);
    }
  }
  if (kept.size() < static_cast<std::size_t>(kWeightCount)) {
    throw Error("calibration needs at least " + std::to_string(kWeightCount) +
                " valid samples (one per weight), got " + std::to_string(kept.size()) + " of " +
                std::to_string(samples.size()) + " (" + std::to_string(skipped_) +
                " skipped for non-finite/zero field matrix or distance, " +
                std::to_string(excluded_) + " beyond max distance " +
                std::to_string(max_distance_m) + " m)");
  }
  const std::size_t n = kept.size();
  theta_.resize(9 * n);
  truth_m_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Matrix3d& theta = kept[i]->theta;
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) theta_[(3 * k + c) * n + i] = theta(c, k);
    truth_m_[i] = kept[i]->true_distance_m;
  }
}

double CalibrationProblem::cost_m2(const PairWeights& w) const {
  const double* t[9];
  for (int j = 0; j < 9; ++j) t[j] = theta_row(j);
  const FormCoefficients q = form_coefficients(w, w, 1.0);
  const std::size_t n = sample_count();
  double sum_sq = 0.0;
  for (std::size_t start = 0; start < n; start += kFormBlock)
    sum_sq += form_block<false>(t, truth_m(), start, std::min(n, start + kFormBlock), q, nullptr);
  return sum_sq / static_cast<double>(n);
}

namespace {

// c(w) and dc/dw by the quadratic form; with per-sample outputs, also r^ and 1/s.
double cost_gradient_pass(const CalibrationProblem& p, const PairWeights& w, PairWeights& gradient,
                          double* rhat_out, double* inv_s_out) {
  const double* t[9];
  for (int j = 0; j < 9; ++j) t[j] = p.theta_row(j);
  const FormCoefficients q = form_coefficients(w, w, 1.0);
  const std::size_t n = p.sample_count();
  double sum_sq = 0.0;
  double sums[18] = {};
  for (std::size_t start = 0; start < n; start += kFormBlock) {
    const std::size_t end = std::min(n, start + kFormBlock);
    sum_sq += rhat_out != nullptr
                  ? form_block<true, true>(t, p.truth_m(), start, end, q, sums, rhat_out, inv_s_out)
                  : form_block<true>(t, p.truth_m(), start, end, q, sums);
  }
  // dc/dW_k = (2/N) W_k S_k with S_k symmetric from its six sums.
  const double scale = 2.0 / static_cast<double>(n);
  for (int k = 0; k < 3; ++k) {
    const double* sk = sums + 6 * k;
    const double s_mat[3][3] = {
        {sk[0], sk[3], sk[4]}, {sk[3], sk[1], sk[5]}, {sk[4], sk[5], sk[2]}};
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        double acc = 0.0;
        for (int j = 0; j < 3; ++j) acc += w[9 * k + 3 * r + j] * s_mat[j][c];
        gradient[9 * k + 3 * r + c] = scale * acc;
      }
  }
  return sum_sq / static_cast<double>(n);
}

}  // namespace

double CalibrationProblem::cost_and_gradient(const PairWeights& w, PairWeights& gradient) const {
  return cost_gradient_pass(*this, w, gradient, nullptr, nullptr);
}

void CalibrationProblem::residuals_and_jacobian(const PairWeights& w, Eigen::VectorXd& residuals_m,
                                                Jacobian& jacobian) const {
  const std::size_t n = sample_count();
  residuals_m.resize(static_cast<Eigen::Index>(n));
  jacobian.resize(static_cast<Eigen::Index>(n), kWeightCount);
  ChunkScratch scratch;
  for (std::size_t start = 0; start < n; start += kChunk) {
    const std::size_t len = std::min(kChunk, n - start);
    evaluate_chunk(*this, start, len, w, scratch);
    for (std::size_t i = 0; i < len; ++i) {
      const auto row = static_cast<Eigen::Index>(start + i);
      residuals_m(row) = scratch.rho[i];
      const double f = scratch.factor[i];
      for (int k = 0; k < 3; ++k)
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < 3; ++c)
            jacobian(row, 9 * k + 3 * r + c) =
                f * scratch.u[3 * k + r][i] * theta_row(3 * k + c)[start + i];
    }
  }
}

double CalibrationProblem::normal_equations(const PairWeights& w, NormalMatrix& jtj,
                                            WeightVector& jtr) const {
  // J in chunks of kChunk rows on the stack, accumulated with a GEMM per chunk.
  using ChunkJacobian = Eigen::Matrix<double, Eigen::Dynamic, kWeightCount, Eigen::ColMajor,
                                      static_cast<int>(kChunk), kWeightCount>;
  ChunkScratch scratch;
  ChunkJacobian jc;
  jtj.setZero();
  jtr.setZero();
  double sum_sq = 0.0;
  const std::size_t n = sample_count();
  for (std::size_t start = 0; start < n; start += kChunk) {
    const std::size_t len = std::min(kChunk, n - start);
    sum_sq += evaluate_chunk(*this, start, len, w, scratch);
    jc.resize(static_cast<Eigen::Index>(len), kWeightCount);
    for (int k = 0; k < 3; ++k) {
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) {
          const double* u = scratch.u[3 * k + r];
          const double* t = theta_row(3 * k + c) + start;
          double* col = jc.col(9 * k + 3 * r + c).data();
#pragma omp simd
          for (std::size_t i = 0; i < len; ++i) col[i] = scratch.factor[i] * u[i] * t[i];
        }
      }
    }
    jtj.selfadjointView<Eigen::Lower>().rankUpdate(jc.transpose());
    // J^T rho as 27 dot products (Eigen's row-major GEMV kernel trips a GCC 12
    // -Wuninitialized false positive in its AVX-512 reduction).
    for (int j = 0; j < kWeightCount; ++j) {
      const double* col = jc.col(j).data();
      double acc = 0.0;
#pragma omp simd reduction(+ : acc)
      for (std::size_t i = 0; i < len; ++i) acc += col[i] * scratch.rho[i];
      jtr(j) += acc;
    }
  }
  jtj.triangularView<Eigen::StrictlyUpper>() = jtj.transpose();
  const double inv_n = 1.0 / static_cast<double>(n);
  jtj *= inv_n;
  jtr *= inv_n;
  return sum_sq * inv_n;
}

void LineCost::resize(std::size_t n) {
  beta_.resize(n);
  gamma_.resize(n);
  rhat0_m_.resize(n);
  block_bounds_.resize((n + kLineBlock - 1) / kLineBlock);
}

void LineCost::prepare(const CalibrationProblem& problem, const PairWeights& weights,
                       const PairWeights& direction) {
  const std::size_t n = problem.sample_count();
  resize(n);
  // Pass 1: r^ and 1/s at w (gamma_ holds 1/s until finish() overwrites it).
  const double* t[9];
  for (int j = 0; j < 9; ++j) t[j] = problem.theta_row(j);
  const FormCoefficients q = form_coefficients(weights, weights, 1.0);
  for (std::size_t start = 0; start < n; start += kFormBlock) {
    form_block<false, true>(t, problem.truth_m(), start, std::min(n, start + kFormBlock), q,
                            nullptr, rhat0_m_.data(), gamma_.data());
  }
  finish(problem, weights, direction);
}

double LineCost::prepare_descent(const CalibrationProblem& problem, const PairWeights& weights,
                                 PairWeights& gradient) {
  resize(problem.sample_count());
  const double cost =
      cost_gradient_pass(problem, weights, gradient, rhat0_m_.data(), gamma_.data());
  finish(problem, weights, gradient);
  return cost;
}

void LineCost::finish(const CalibrationProblem& problem, const PairWeights& weights,
                      const PairWeights& direction) {
  const std::size_t n = problem.sample_count();
  truth_m_ = problem.truth_m();
  // -2 u.v and ||v||^2 as quadratic forms in theta~ (u = W theta~, v = D theta~).
  const FormCoefficients qb = form_coefficients(weights, direction, -2.0);
  const FormCoefficients qc = form_coefficients(direction, direction, 1.0);
  const double* pb = qb.data();
  const double* pc = qc.data();
  const double* const tx0 = problem.theta_row(0);
  const double* const tx1 = problem.theta_row(1);
  const double* const tx2 = problem.theta_row(2);
  const double* const ty0 = problem.theta_row(3);
  const double* const ty1 = problem.theta_row(4);
  const double* const ty2 = problem.theta_row(5);
  const double* const tz0 = problem.theta_row(6);
  const double* const tz1 = problem.theta_row(7);
  const double* const tz2 = problem.theta_row(8);
  double* beta = beta_.data();
  double* gamma = gamma_.data();  // in: 1/s, out: gamma
  const double* rhat0 = rhat0_m_.data();
  const double* truth = truth_m_;
  ray_ = {};
  for (std::size_t start = 0, block = 0; start < n; start += kLineBlock, ++block) {
    const std::size_t end = std::min(n, start + kLineBlock);
    double beta_max = 0.0;
    double gamma_max = 0.0;
#pragma omp simd reduction(max : beta_max, gamma_max)
    for (std::size_t i = start; i < end; ++i) {
      const double x0 = tx0[i], x1 = tx1[i], x2 = tx2[i];
      const double y0 = ty0[i], y1 = ty1[i], y2 = ty2[i];
      const double z0 = tz0[i], z1 = tz1[i], z2 = tz2[i];
      const double bi = coil_form(pb, x0, x1, x2) + coil_form(pb + 6, y0, y1, y2) +
                        coil_form(pb + 12, z0, z1, z2);
      const double ci = coil_form(pc, x0, x1, x2) + coil_form(pc + 6, y0, y1, y2) +
                        coil_form(pc + 12, z0, z1, z2);
      const double inv_s = gamma[i];
      const double b = bi * inv_s;
      const double g = ci * inv_s;
      beta[i] = b;
      gamma[i] = g;
      const double abs_b = std::abs(b);
      beta_max = beta_max > abs_b ? beta_max : abs_b;
      gamma_max = gamma_max > g ? gamma_max : g;
    }
    // The sums for compare(), in a loop of their own: fused into the one above, the
    // accumulators spill.
    double gamma_abs_max = 0.0;
    double abs_e_max = 0.0;
    double r_min = std::numeric_limits<double>::infinity();
    double e2 = 0.0, a_b = 0.0, a_g = 0.0, a_bb = 0.0, a_bg = 0.0, a_gg = 0.0, q_bb = 0.0,
           q_bg = 0.0, q_abs_bg = 0.0, q_gg = 0.0, abs_a = 0.0, q_sum = 0.0;
#pragma omp simd reduction(max : gamma_abs_max, abs_e_max) reduction(min : r_min) reduction(+ : e2, a_b, a_g, a_bb, a_bg, a_gg, q_bb, q_bg, q_abs_bg, q_gg, abs_a, q_sum)
    for (std::size_t i = start; i < end; ++i) {
      const double b = beta[i];
      const double g = gamma[i];
      const double abs_g = std::abs(g);
      gamma_abs_max = gamma_abs_max > abs_g ? gamma_abs_max : abs_g;
      const double r = rhat0[i];
      const double e = r - truth[i];
      const double a = e * r;
      const double q = r * r;
      const double bb = b * b, bg = b * g, gg = g * g;
      e2 += e * e;
      a_b += a * b;
      a_g += a * g;
      a_bb += a * bb;
      a_bg += a * bg;
      a_gg += a * gg;
      q_bb += q * bb;
      q_bg += q * bg;
      q_abs_bg += q * std::abs(bg);
      q_gg += q * gg;
      abs_a += std::abs(a);
      q_sum += q;
      const double abs_e = std::abs(e);
      abs_e_max = abs_e_max > abs_e ? abs_e_max : abs_e;
      r_min = r_min < r ? r_min : r;
    }
    block_bounds_[block] = {beta_max, gamma_max};
    RaySums& t = ray_;
    t.e2 += e2;
    t.a_b += a_b;
    t.a_g += a_g;
    t.a_bb += a_bb;
    t.a_bg += a_bg;
    t.a_gg += a_gg;
    t.q_bb += q_bb;
    t.q_bg += q_bg;
    t.q_gg += q_gg;
    t.abs_a += abs_a;
    t.q += q_sum;
    t.q_abs_bg += q_abs_bg;
    t.abs_e_max = std::max(t.abs_e_max, abs_e_max);
    t.r_min = std::min(t.r_min, r_min);
    t.beta_abs_max = std::max(t.beta_abs_max, beta_max);
    t.gamma_abs_max = std::max(t.gamma_abs_max, gamma_abs_max);
  }
}

LineCost::Verdict LineCost::compare(double alpha, double bound_m2) const {
  // Binomial coefficients of (1 + h)^(-1/6); |c_k| decreases with k, so the tails are
  //   |sum_{k>=2} c_k h^k| <= |c2| |h|^2 / (1 - H),  |sum_{k>=3} c_k h^k| <= |c3| |h|^3 / (1 - H)
  // for |h| <= H < 1.
  constexpr double c1 = -1.0 / 6.0;
  constexpr double c2 = 7.0 / 72.0;
  constexpr double c3 = -91.0 / 1296.0;
  constexpr double kMaxH = 0.5;
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  const RaySums& t = ray_;
  const double n = static_cast<double>(beta_.size());
  const double x = std::abs(alpha);
  // |h_n| = |alpha beta_n + alpha^2 gamma_n| <= x |beta_n| + x^2 |gamma_n| <= H.
  const double big_h = x * (t.beta_abs_max + x * t.gamma_abs_max);
  if (!(big_h <= kMaxH) || !std::isfinite(bound_m2)) return Verdict::unknown;
  // With e(alpha) = e + r^(0) ((1 + h)^(-1/6) - 1):
  //   e(alpha)^2 = e^2 + 2 a (c1 h + c2 h^2 + T3) + q (c1 h + T2)^2,
  // |T3| <= |c3| |h|^3 / (1 - H), |T2| <= |c2| h^2 / (1 - H); h^2 expanded in alpha.
  const double a2 = alpha * alpha;
  const double a3 = a2 * alpha;
  const double a4 = a2 * a2;
  const double poly = t.e2 + 2.0 * c1 * (alpha * t.a_b + a2 * t.a_g) +
                      2.0 * c2 * (a2 * t.a_bb + 2.0 * a3 * t.a_bg + a4 * t.a_gg) +
                      c1 * c1 * (a2 * t.q_bb + 2.0 * a3 * t.q_bg + a4 * t.q_gg);
  // sum q |h|^3 <= H sum q (x |beta| + x^2 |gamma|)^2, and |a| = |e| r <= (|e|max / r_min) q.
  const double h_q = big_h * a2 * (t.q_bb + x * (2.0 * t.q_abs_bg + x * t.q_gg));  // >= sum q |h|^3
  const double h_a = (t.abs_e_max / t.r_min) * h_q;  // >= sum |a| |h|^3
  const double inv = 1.0 / (1.0 - big_h);
  // 2 a T3, and q (2 c1 h T2 + T2^2) with |T2|^2 <= c2^2 H |h|^3 / (1 - H)^2.
  const double tail = 2.0 * std::abs(c3) * h_a * inv +
                      (2.0 * std::abs(c1) * c2 * inv + c2 * c2 * big_h * inv * inv) * h_q;
  // Round-off: each sum above is off by at most ~N eps times the sum of its terms'
  // magnitudes, and every term with a power alpha^k is bounded by |a| H or q H^2;
  // cost_m2's own per-sample error (a few ulp of r^(0) in e(alpha)) is within
  // 64 eps (sum |a| + H sum q). 64 is a wide margin over the worst case.
  const double magnitude = t.e2 + std::abs(poly) +
                           t.abs_a * (4.0 * std::abs(c1) * big_h + 8.0 * c2 * big_h * big_h) +
                           4.0 * c1 * c1 * t.q * big_h * big_h;
  const double rounding = 64.0 * kEps * (n * magnitude + t.abs_a + big_h * t.q);
  const double err = tail + rounding;
  const double bound_sum = bound_m2 * n;
  if (!std::isfinite(poly) || !std::isfinite(err)) return Verdict::unknown;
  if (poly - err > bound_sum) return Verdict::above;
  if (poly + err < bound_sum) return Verdict::below;
  return Verdict::unknown;
}

double LineCost::cost_m2(double alpha, double stop_above_m2) const {
  // (1 + h)^(-1/6) for |h| <= kMaxStep by its Taylor series to h^8: the next term is
  // below 0.0285 * 0.02^9 = 1.5e-17, under the round-off of the sum.
  constexpr double kMaxStep = 0.02;
  constexpr double c1 = -1.0 / 6.0;
  constexpr double c2 = c1 * (c1 - 1.0) / 2.0;
  constexpr double c3 = c2 * (c1 - 2.0) / 3.0;
  constexpr double c4 = c3 * (c1 - 3.0) / 4.0;
  constexpr double c5 = c4 * (c1 - 4.0) / 5.0;
  constexpr double c6 = c5 * (c1 - 5.0) / 6.0;
  constexpr double c7 = c6 * (c1 - 6.0) / 7.0;
  constexpr double c8 = c7 * (c1 - 7.0) / 8.0;
  const std::size_t n = beta_.size();
  const double stop_sum = stop_above_m2 * static_cast<double>(n);
  const double* beta = beta_.data();
  const double* gamma = gamma_.data();
  const double* rhat0 = rhat0_m_.data();
  const double* truth = truth_m_;
  const double abs_alpha = std::abs(alpha);
  double total = 0.0;
  for (std::size_t start = 0, block = 0; start < n; start += kLineBlock, ++block) {
    const std::size_t end = std::min(n, start + kLineBlock);
    const BlockBounds& bb = block_bounds_[block];
    // |h| = |alpha beta + alpha^2 gamma| bounded for the whole block from its extremes.
    const bool small_steps = abs_alpha * (bb.beta_abs_max + abs_alpha * bb.gamma_max) <= kMaxStep;
    double sum_sq = 0.0;
    double out_of_range = 0.0;
    if (small_steps) {
      // The common case once the descent is under way: a polynomial, no root.
#pragma omp simd reduction(+ : sum_sq)
      for (std::size_t i = start; i < end; ++i) {
        const double h = alpha * (beta[i] + alpha * gamma[i]);
        const double p =
            1.0 +
            h * (c1 + h * (c2 + h * (c3 + h * (c4 + h * (c5 + h * (c6 + h * (c7 + h * c8)))))));
        const double rho = rhat0[i] * p - truth[i];
        sum_sq += rho * rho;
      }
    } else {
#pragma omp simd reduction(+ : sum_sq, out_of_range)
      for (std::size_t i = start; i < end; ++i) {
        const double sigma = 1.0 + alpha * (beta[i] + alpha * gamma[i]);
        const double rho = rhat0[i] * inv_sixth_root(sigma) - truth[i];
        sum_sq += rho * rho;
        out_of_range += out_of_range_flag(sigma);
      }
    }
    if (out_of_range != 0.0) {
      sum_sq = 0.0;
      for (std::size_t i = start; i < end; ++i) {
        const double sigma = 1.0 + alpha * (beta[i] + alpha * gamma[i]);
        const double root =
            sum_in_range(sigma) ? inv_sixth_root(sigma) : inv_sixth_root_slow(sigma);
        const double rho = rhat0[i] * root - truth[i];
        sum_sq += rho * rho;
      }
    }
    total += sum_sq;
    // Every term is >= 0, so a partial sum above the bound settles the comparison.
    if (!(total <= stop_sum)) return std::numeric_limits<double>::infinity();
  }
  return total / static_cast<double>(n);
}

}  // namespace metrack::calibration
