#pragma once
// The optical reference as a track of node positions over time, and its
// resampling onto the estimates' time stamps
// (docs/user/formats/formats.md#reference-tsv-the-optical-reference): positions are interpolated
// linearly between valid samples at most max_gap_s apart, never across a longer gap; distances
// follow from positions.
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace metrack {

struct ReferenceTrack {
  std::vector<double> time_s;  // strictly increasing
  std::vector<std::string> nodes;
  // positions[node][sample]; a NaN component marks a missing sample.
  std::vector<std::vector<Eigen::Vector3d>> positions_m;
  // orientations[node][sample] (the node's axes in the reference frame), or
  // an empty series for a node without quaternion columns; NaN = missing.
  std::vector<std::vector<Eigen::Quaterniond>> orientations;

  int node_index(const std::string& name) const;  // -1 if absent
};

inline constexpr double kMaxReferenceGapS = 0.1;

// Distance between two nodes at each (ascending) time stamp; NaN where either
// node cannot be interpolated there.
std::vector<double> reference_distances(const ReferenceTrack& track, int node_a, int node_b,
                                        const std::vector<double>& times_s,
                                        double max_gap_s = kMaxReferenceGapS);

// Position of one node at ascending time stamps (NaN vector where unavailable).
std::vector<Eigen::Vector3d> interpolate_positions(const ReferenceTrack& track, int node,
                                                   const std::vector<double>& times_s,
                                                   double max_gap_s = kMaxReferenceGapS);

}  // namespace metrack
