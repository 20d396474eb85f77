#include "core/reference.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace metrack {

int ReferenceTrack::node_index(const std::string& name) const {
  const auto it = std::find(nodes.begin(), nodes.end(), name);
  return it == nodes.end() ? -1 : static_cast<int>(it - nodes.begin());
}

namespace {
bool valid(const Eigen::Vector3d& p) { return p.allFinite(); }
}  // namespace

std::vector<Eigen::Vector3d> interpolate_positions(const ReferenceTrack& track, int node,
                                                   const std::vector<double>& times,
                                                   double max_gap_s) {
  const Eigen::Vector3d missing = Eigen::Vector3d::Constant(std::numeric_limits<double>::quiet_NaN());
  std::vector<Eigen::Vector3d> out(times.size(), missing);
  const auto& t = track.time_s;
  const auto& p = track.positions_m.at(node);
  // Indices of valid samples, walked with one cursor: times are ascending.
  std::vector<std::size_t> ok;
  for (std::size_t i = 0; i < t.size(); ++i)
    if (valid(p[i])) ok.push_back(i);
  std::size_t cursor = 0;
  for (std::size_t k = 0; k < times.size(); ++k) {
    const double x = times[k];
    if (ok.empty() || !std::isfinite(x)) continue;
    while (cursor + 1 < ok.size() && t[ok[cursor + 1]] <= x) ++cursor;
    const std::size_t i0 = ok[cursor];
    if (x == t[i0]) {
      out[k] = p[i0];
      continue;
    }
    if (x < t[i0] || cursor + 1 >= ok.size()) continue;  // outside the valid span
    const std::size_t i1 = ok[cursor + 1];
    const double gap = t[i1] - t[i0];
    if (gap > max_gap_s) continue;
    const double w = (x - t[i0]) / gap;
    out[k] = (1.0 - w) * p[i0] + w * p[i1];
  }
  return out;
}

std::vector<double> reference_distances(const ReferenceTrack& track, int node_a, int node_b,
                                        const std::vector<double>& times, double max_gap_s) {
  const auto a = interpolate_positions(track, node_a, times, max_gap_s);
  const auto b = interpolate_positions(track, node_b, times, max_gap_s);
  std::vector<double> out(times.size());
  for (std::size_t k = 0; k < times.size(); ++k) out[k] = (b[k] - a[k]).norm();  // NaN propagates
  return out;
}

}  // namespace metrack
