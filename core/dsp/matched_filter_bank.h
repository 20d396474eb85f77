#pragma once
// Matched-filter bank (docs/dev/architecture.md#matched-filter-demodulation): for every channel and
// carrier f_k,
//   X = (2/L) * sum_{n=end-L}^{end-1} v[n] exp(-j 2 pi f_k n / fs)
// with the *global* sample index n, so a steady carrier gives the same phasor
// in every frame. Frames (hop F) and the window (L) are split into blocks of
// B = gcd(F, L) samples; each block's partial sum is computed once, rotated to
// the global phase of its first sample, and kept in a ring of L/B blocks. A
// window is the sum of its blocks: every sample is multiplied by each carrier
// exactly once, whatever the overlap, and nothing drifts over hours.
//
// Two channel groups: "element" channels are demodulated at every carrier (a
// matrix product per block), "shunt" channels each at one carrier.
//
// Optionally (amplitude_slopes, the precise estimator) the element channels
// also get first moments per block, and each window a joint fit of all
// carriers with linear amplitude trends (element_fit_phasor).
//
// Lifecycle: construct (allocates everything) -> push_frame() per frame ->
// read phasors. push_frame never allocates.
#include <complex>
#include <vector>

#include <Eigen/Core>

#include "core/units.h"

namespace metrack::dsp {

class MatchedFilterBank {
 public:
  using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

  // carriers_hz: the carriers of the element group; shunt_carrier[s]: index into
  // carriers_hz of shunt channel s.
  MatchedFilterBank(int window_length, int frame_size, double sample_rate_hz,
                    std::vector<double> carriers_hz, int element_channels,
                    std::vector<int> shunt_carrier, bool amplitude_slopes = false);

  // One frame (frame_size rows; one column per channel of the group):
  // elements sample-major, shunts channel-major (each shunt's samples
  // contiguous). frame_start = global index of the frame's first sample; frames
  // must come in order without gaps (the first may start anywhere).
  void push_frame(const Eigen::Ref<const RowMatrix>& elements,
                  const Eigen::Ref<const Eigen::MatrixXd>& shunts, SampleIndex frame_start);

  // True once L samples have been pushed: the phasors below are then valid.
  bool window_full() const { return pushed_ >= window_length_; }
  SampleIndex window_end() const { return next_start_; }

  std::complex<double> element_phasor(int channel, int carrier) const {
    return element_window_[static_cast<std::size_t>(carrier) * element_channels_ + channel];
  }
  // With amplitude_slopes: the carrier's amplitude at the window's centre
  // from a joint fit of every carrier with a linear amplitude trend over the
  // window, same phase convention as element_phasor. A carrier whose
  // amplitude changes within the window leaks into its neighbours' plain
  // sums (50 Hz apart: two cycles in 40 ms, orthogonal only while steady);
  // the fit removes that first-order leakage (images at -f included).
  // Zero without amplitude_slopes.
  std::complex<double> element_fit_phasor(int channel, int carrier) const {
    return slopes_ ? element_fit_[static_cast<std::size_t>(carrier) * element_channels_ + channel]
                   : std::complex<double>{};
  }
  bool amplitude_slopes() const { return slopes_; }
  std::complex<double> shunt_phasor(int shunt) const { return shunt_window_[shunt]; }

  int block_size() const { return block_; }
  int carrier_count() const { return static_cast<int>(carriers_hz_.size()); }

 private:
  std::complex<double> rotation(int carrier, SampleIndex n0) const;
  void sum_window();

  int window_length_, frame_size_, block_, ring_blocks_;
  double sample_rate_hz_;
  std::vector<double> carriers_hz_;
  int element_channels_;
  std::vector<int> shunt_carrier_;

  Eigen::MatrixXd table_;    // 2K x B: cos(w_k m) and -sin(w_k m) rows
  Eigen::MatrixXd partial_;  // 2K x element_channels, one block
  std::vector<std::complex<double>> frame_rotation_, block_step_;
  std::vector<double> shunt_cos_, shunt_sin_;  // [shunt][m]
  // Ring of block sums: [block][carrier][channel] and [block][shunt].
  std::vector<std::complex<double>> element_ring_, shunt_ring_;
  std::vector<std::complex<double>> element_window_, shunt_window_;
  int ring_head_ = 0;  // next block slot to write
  // Amplitude slopes: each block's first moment sum_m m x e (ring like the
  // plain sums), and the joint fit's operator from [X; Y] (phases at the
  // window centre) to the centre amplitudes.
  bool slopes_ = false;
  Eigen::MatrixXd table1_, partial1_;  // 2K x B: m cos(w_k m), -m sin(w_k m)
  std::vector<std::complex<double>> element_ring1_, element_fit_;
  Eigen::MatrixXd fit_;  // 2K x 4K, real and imaginary parts interleaved
  Eigen::VectorXd fit_in_, fit_out_;
  std::vector<std::complex<double>> to_centre_;
  void fit_window();
  SampleIndex pushed_ = 0;
  SampleIndex next_start_ = 0;
};

}  // namespace metrack::dsp
