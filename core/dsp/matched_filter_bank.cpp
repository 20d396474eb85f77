#include "core/dsp/matched_filter_bank.h"

#include <Eigen/LU>

#include <cassert>
#include <cmath>
#include <numeric>

namespace metrack::dsp {

namespace {
// partial (R x C, column-major) = table (R x B, column-major) * x (B x C,
// row-major) with compile-time R and C: the R*C accumulators stay in vector
// registers (144 doubles = 18 AVX-512 registers for the 2 x 4 rig) while the
// block streams through, which Eigen's general GEMM (packing both operands on
// every call) does not manage for these small shapes.
template <int R, int C>
void block_product(const double* table, const double* x, int block, double* partial) {
  double acc[C][R] = {};
  for (int m = 0; m < block; ++m) {
    const double* t = table + static_cast<std::size_t>(m) * R;
    const double* xm = x + static_cast<std::size_t>(m) * C;
    for (int c = 0; c < C; ++c) {
      const double v = xm[c];
#pragma omp simd
      for (int r = 0; r < R; ++r) acc[c][r] += t[r] * v;
    }
  }
  for (int c = 0; c < C; ++c)
    for (int r = 0; r < R; ++r) partial[static_cast<std::size_t>(c) * R + r] = acc[c][r];
}
}  // namespace

MatchedFilterBank::MatchedFilterBank(int window_length, int frame_size, double sample_rate_hz,
                                     std::vector<double> carriers_hz, int element_channels,
                                     std::vector<int> shunt_carrier, bool amplitude_slopes)
    : window_length_(window_length),
      frame_size_(frame_size),
      block_(std::gcd(window_length, frame_size)),
      ring_blocks_(window_length / std::gcd(window_length, frame_size)),
      sample_rate_hz_(sample_rate_hz),
      carriers_hz_(std::move(carriers_hz)),
      element_channels_(element_channels),
      shunt_carrier_(std::move(shunt_carrier)) {
  const int k = carrier_count();
  table_.resize(2 * k, block_);
  for (int c = 0; c < k; ++c) {
    for (int m = 0; m < block_; ++m) {
      const std::complex<double> e = rotation(c, m);
      table_(2 * c, m) = e.real();
      table_(2 * c + 1, m) = e.imag();
    }
  }
  partial_.resize(2 * k, element_channels_);
  frame_rotation_.resize(k);
  const std::size_t ns = shunt_carrier_.size();
  shunt_cos_.resize(static_cast<std::size_t>(block_) * ns);
  shunt_sin_.resize(static_cast<std::size_t>(block_) * ns);
  for (std::size_t s = 0; s < ns; ++s)
    for (int m = 0; m < block_; ++m) {
      shunt_cos_[s * block_ + m] = table_(2 * shunt_carrier_[s], m);
      shunt_sin_[s * block_ + m] = table_(2 * shunt_carrier_[s] + 1, m);
    }
  block_step_.resize(k);
  for (int c = 0; c < k; ++c) block_step_[c] = rotation(c, block_);
  element_ring_.assign(static_cast<std::size_t>(ring_blocks_) * k * element_channels_, {});
  shunt_ring_.assign(static_cast<std::size_t>(ring_blocks_) * shunt_carrier_.size(), {});
  element_window_.assign(static_cast<std::size_t>(k) * element_channels_, {});
  shunt_window_.assign(shunt_carrier_.size(), {});
  slopes_ = amplitude_slopes;
  if (slopes_) {
    table1_ = table_;
    for (int m = 0; m < block_; ++m) table1_.col(m) *= m;
    partial1_.resize(2 * k, element_channels_);
    element_ring1_.assign(element_ring_.size(), {});
    element_fit_.assign(element_window_.size(), {});
    // The window's samples u (offsets from its centre) carry
    //   x(u) = sum_c Re[(a_c + b_c u) exp(j w_c u)],
    // so X_r = (1/L) sum_c sum_u (a_c + b_c u) e^{j(w_c - w_r)u}
    //                         + (a_c* + b_c* u) e^{-j(w_c + w_r)u},
    // and Y_r (the first moment) the same with one more factor u. The images
    // (a_c*, b_c*) matter in Y: there the slopes' own terms are small too. A
    // real system of 4K equations in the 4K real and imaginary parts;
    // fit_ is the rows of its inverse that give the a_c.
    const double L = window_length_;
    Eigen::MatrixXd A(4 * k, 4 * k);
    for (int r = 0; r < k; ++r)
      for (int c = 0; c < k; ++c) {
        const double dw = kTwoPi * (carriers_hz_[c] - carriers_hz_[r]) / sample_rate_hz_;
        const double sw = kTwoPi * (carriers_hz_[c] + carriers_hz_[r]) / sample_rate_hz_;
        std::complex<double> m[3] = {}, im[3] = {};  // sum u^p e^{j dw u}, sum u^p e^{-j sw u}
        for (int i = 0; i < window_length_; ++i) {
          const double u = i - 0.5 * (L - 1);
          const std::complex<double> d(std::cos(dw * u), std::sin(dw * u));
          const std::complex<double> g(std::cos(sw * u), -std::sin(sw * u));
          for (int p = 0; p < 3; ++p) {
            const double up = p == 0 ? 1.0 : (p == 1 ? u : u * u);
            m[p] += up * d;
            im[p] += up * g;
          }
        }
        // (measurement, unknown, power of u): X_r <- a_c (0), b_c (1); Y_r <- a_c (1), b_c (2).
        const int terms[4][3] = {{r, c, 0}, {r, k + c, 1}, {k + r, c, 1}, {k + r, k + c, 2}};
        for (const auto& t : terms) {
          const std::complex<double> direct = m[t[2]] / L, image = im[t[2]] / L;
          const std::complex<double> re = direct + image;  // on Re v
          const std::complex<double> imag = std::complex<double>(0, 1) * (direct - image);  // Im v
          A(2 * t[0], 2 * t[1]) = re.real();
          A(2 * t[0] + 1, 2 * t[1]) = re.imag();
          A(2 * t[0], 2 * t[1] + 1) = imag.real();
          A(2 * t[0] + 1, 2 * t[1] + 1) = imag.imag();
        }
      }
    fit_ = A.partialPivLu().inverse().topRows(2 * k);
    fit_in_.resize(4 * k);
    fit_out_.resize(2 * k);
    to_centre_.resize(k);
  }
}

// exp(-j 2 pi f n / fs) with the phase reduced exactly: f*n is formed in long
// double (exact for integer carriers up to ~1e15 samples) before the modulo.
std::complex<double> MatchedFilterBank::rotation(int carrier, SampleIndex n0) const {
  const long double cycles_ld =
      std::fmod(static_cast<long double>(carriers_hz_[carrier]) * static_cast<long double>(n0),
                static_cast<long double>(sample_rate_hz_)) /
      static_cast<long double>(sample_rate_hz_);
  const double phase = -kTwoPi * static_cast<double>(cycles_ld);
  return {std::cos(phase), std::sin(phase)};
}

void MatchedFilterBank::push_frame(const Eigen::Ref<const RowMatrix>& elements,
                                   const Eigen::Ref<const Eigen::MatrixXd>& shunts,
                                   SampleIndex frame_start) {
  assert(elements.rows() == frame_size_ && elements.cols() == element_channels_);
  assert(shunts.rows() == frame_size_ &&
         shunts.cols() == static_cast<Eigen::Index>(shunt_carrier_.size()));
  if (pushed_ == 0) next_start_ = frame_start;  // a run may start part-way into a recording
  assert(frame_start == next_start_);
  const int k = carrier_count();
  const int nch = element_channels_;
  const int n_shunts = static_cast<int>(shunt_carrier_.size());
  // Exact phase of the frame's first sample once per frame; within the frame
  // the few block steps add round-off of ~1e-16 only.
  for (int c = 0; c < k; ++c) frame_rotation_[c] = rotation(c, frame_start);
  const bool fast =
      2 * k == 12 && nch == 12 && elements.innerStride() == 1 && elements.outerStride() == 12;
  for (int b = 0; b < frame_size_ / block_; ++b) {
    // data() + offset, not &v[offset]: a bank without shunts (or elements)
    // has an empty ring, and v[0] of an empty vector is undefined (UBSan).
    auto* ring_e = element_ring_.data() + static_cast<std::size_t>(ring_head_) * k * nch;
    auto* ring_s = shunt_ring_.data() + static_cast<std::size_t>(ring_head_) * n_shunts;
    if (nch > 0) {
      // One block of the element channels against `table` (plain sums or
      // first moments), each sum rotated to the block's global phase.
      const auto demodulate = [&](const Eigen::MatrixXd& table, Eigen::MatrixXd& partial,
                                  std::complex<double>* ring) {
        if (fast)
          block_product<12, 12>(table.data(),
                                elements.data() + static_cast<std::size_t>(b) * block_ * 12, block_,
                                partial.data());
        else
          partial.noalias() = table * elements.middleRows(b * block_, block_);
        for (int ch = 0; ch < nch; ++ch) {
          const double* col = partial.data() + static_cast<std::size_t>(ch) * 2 * k;  // 2K x nch
          for (int c = 0; c < k; ++c)
            ring[c * nch + ch] =
                frame_rotation_[c] * std::complex<double>(col[2 * c], col[2 * c + 1]);
        }
      };
      demodulate(table_, partial_, ring_e);
      if (slopes_)
        demodulate(table1_, partial1_,
                   element_ring1_.data() + static_cast<std::size_t>(ring_head_) * k * nch);
    }
    // Shunts, each at its own carrier: contiguous samples against a
    // contiguous table row.
    for (int s = 0; s < n_shunts; ++s) {
      const double* x = shunts.col(s).data() + static_cast<std::size_t>(b) * block_;
      const double* tc = &shunt_cos_[static_cast<std::size_t>(s) * block_];
      const double* ts = &shunt_sin_[static_cast<std::size_t>(s) * block_];
      double re = 0.0, im = 0.0;
#pragma omp simd reduction(+ : re, im)
      for (int m = 0; m < block_; ++m) {
        re += x[m] * tc[m];
        im += x[m] * ts[m];
      }
      ring_s[s] = frame_rotation_[shunt_carrier_[s]] * std::complex<double>(re, im);
    }
    for (int c = 0; c < k; ++c) frame_rotation_[c] *= block_step_[c];
    ring_head_ = (ring_head_ + 1) % ring_blocks_;
  }
  pushed_ += frame_size_;
  next_start_ += frame_size_;
  if (window_full()) sum_window();
}

void MatchedFilterBank::sum_window() {
  const int k = carrier_count();
  const std::size_t ne = static_cast<std::size_t>(k) * element_channels_;
  const std::size_t ns = shunt_carrier_.size();
  const double scale = 2.0 / window_length_;
  std::fill(element_window_.begin(), element_window_.end(), std::complex<double>{});
  std::fill(shunt_window_.begin(), shunt_window_.end(), std::complex<double>{});
  for (int b = 0; b < ring_blocks_; ++b) {
    const auto* re = element_ring_.data() + b * ne;  // data(): a ring may be empty
    for (std::size_t i = 0; i < ne; ++i) element_window_[i] += re[i];
    const auto* rs = shunt_ring_.data() + b * ns;
    for (std::size_t i = 0; i < ns; ++i) shunt_window_[i] += rs[i];
  }
  for (auto& v : element_window_) v *= scale;
  for (auto& v : shunt_window_) v *= scale;
  if (slopes_) fit_window();
}

void MatchedFilterBank::fit_window() {
  const int k = carrier_count();
  const int nch = element_channels_;
  const double centre = 0.5 * (window_length_ - 1);  // samples after the window's first
  const SampleIndex start = next_start_ - window_length_;
  // exp(+j w_k n_c): from the global phase reference to the window centre's.
  for (int c = 0; c < k; ++c) {
    const double half = kTwoPi * carriers_hz_[c] / sample_rate_hz_ * centre;
    to_centre_[c] =
        std::conj(rotation(c, start)) * std::complex<double>(std::cos(half), std::sin(half));
  }
  const double scale = 2.0 / window_length_;
  const std::size_t per_block = static_cast<std::size_t>(k) * nch;
  for (int ch = 0; ch < nch; ++ch) {
    for (int c = 0; c < k; ++c) {
      // Y = (2/L) sum (n - n_c) x e: each block's moment about its own first
      // sample, moved to the centre with the block's plain sum.
      std::complex<double> y = 0;
      for (int b = 0; b < ring_blocks_; ++b) {
        const int position = (b - ring_head_ + ring_blocks_) % ring_blocks_;  // oldest = 0
        const double offset = position * block_ - centre;
        const std::size_t i = static_cast<std::size_t>(b) * per_block + c * nch + ch;
        y += offset * element_ring_[i] + element_ring1_[i];
      }
      const std::complex<double> x =
          element_window_[static_cast<std::size_t>(c) * nch + ch] * to_centre_[c];
      const std::complex<double> moment = scale * y * to_centre_[c];
      fit_in_(2 * c) = x.real();
      fit_in_(2 * c + 1) = x.imag();
      fit_in_(2 * (k + c)) = moment.real();
      fit_in_(2 * (k + c) + 1) = moment.imag();
    }
    fit_out_.noalias() = fit_ * fit_in_;
    for (int c = 0; c < k; ++c)
      element_fit_[static_cast<std::size_t>(c) * nch + ch] =
          std::complex<double>(fit_out_(2 * c), fit_out_(2 * c + 1)) * std::conj(to_centre_[c]);
  }
}

}  // namespace metrack::dsp
