#pragma once
// Optical reference TSV (docs/user/formats/formats.md): header `time_s` then `<node>_x <node>_y
// <node>_z` (metres) per tracked node, optional `<node>_qw _qx _qy _qz`; `n/a`
// marks a missing value; any rate.
#include <fstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "core/reference.h"

namespace metrack::io {

// Throws on a malformed file: no time_s column, a node lacking one of x/y/z
// (or one of qw/qx/qy/qz when it has any), a value that is not a number,
// NaN spelled out, a quaternion that is not of unit norm, time not increasing.
ReferenceTrack read_reference_tsv(const std::string& path);
ReferenceTrack parse_reference_tsv(std::istream& in, const std::string& origin);

// Throws naming the first node of `nodes` the reference does not track.
void require_reference_nodes(const ReferenceTrack& track, const std::vector<std::string>& nodes,
                             const std::string& path);

class ReferenceWriter {
 public:
  ReferenceWriter(const std::string& path, std::vector<std::string> nodes, bool with_orientation);
  void write(double time_s, const std::vector<Eigen::Vector3d>& positions_m,
             const std::vector<Eigen::Quaterniond>& orientations);
  void close();

 private:
  std::string path_;
  std::ofstream out_;
  std::size_t nodes_;
  bool with_orientation_;
};

}  // namespace metrack::io
