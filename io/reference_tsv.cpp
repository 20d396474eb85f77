#include "io/reference_tsv.h"

#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/input_file.h"
#include "io/tsv.h"

namespace metrack::io {

ReferenceTrack read_reference_tsv(const std::string& path) {
  std::ifstream in = open_input(path, "optical reference");
  return parse_reference_tsv(in, path);
}

namespace {
// A unit quaternion within this of norm 1 is taken as one (motion-capture
// exports round to a few digits); further off, the columns are not an
// orientation.
constexpr double kQuaternionNormTolerance = 0.01;
}  // namespace

ReferenceTrack parse_reference_tsv(std::istream& in, const std::string& path) {
  std::string line;
  if (!std::getline(in, line)) {
    check_read_ok(in, path);
    throw Error(path + ": empty reference file");
  }
  const auto header = tsv::split(line);
  if (header.empty() || header[0] != "time_s")
    throw Error(path + ": the first column must be time_s, found \"" +
                tsv::shown(header.empty() ? "" : header[0]) + "\"");
  ReferenceTrack track;
  // node -> columns of x, y, z and of qw, qx, qy, qz
  std::map<std::string, std::array<int, 3>> columns;
  std::map<std::string, std::array<int, 4>> quaternion_columns;
  std::vector<std::string> order;
  for (std::size_t c = 1; c < header.size(); ++c) {
    const std::string& h = header[c];
    const auto us = h.rfind('_');
    if (us == std::string::npos) continue;  // unknown extra column: ignored
    const std::string node = h.substr(0, us), comp = h.substr(us + 1);
    const int k = comp == "x" ? 0 : comp == "y" ? 1 : comp == "z" ? 2 : -1;
    const int q = comp == "qw" ? 0 : comp == "qx" ? 1 : comp == "qy" ? 2 : comp == "qz" ? 3 : -1;
    if (k >= 0) {
      auto [it, fresh] = columns.emplace(node, std::array<int, 3>{-1, -1, -1});
      if (fresh) order.push_back(node);
      if (it->second[k] >= 0) throw Error(path + ": column " + tsv::shown(h) + " appears twice");
      it->second[k] = static_cast<int>(c);
    } else if (q >= 0) {
      auto [it, fresh] = quaternion_columns.emplace(node, std::array<int, 4>{-1, -1, -1, -1});
      if (it->second[q] >= 0) throw Error(path + ": column " + tsv::shown(h) + " appears twice");
      it->second[q] = static_cast<int>(c);
    }
  }
  for (const auto& node : order) {
    const auto& cols = columns[node];
    for (int k = 0; k < 3; ++k)
      if (cols[k] < 0)
        throw Error(path + ": node " + node + " has no column " + node + "_" + "xyz"[k]);
    track.nodes.push_back(node);
  }
  // Orientation columns of a node without positions are ignored, as are
  // other extra columns.
  for (const auto& [node, cols] : quaternion_columns) {
    if (!columns.count(node)) continue;
    static const char* kNames[4] = {"qw", "qx", "qy", "qz"};
    for (int q = 0; q < 4; ++q)
      if (cols[q] < 0)
        throw Error(path + ": node " + node + " has quaternion columns but no " + node + "_" +
                    kNames[q] + " (give all of _qw _qx _qy _qz, or none)");
  }
  track.positions_m.resize(track.nodes.size());
  track.orientations.resize(track.nodes.size());
  std::size_t line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") continue;
    const auto fields = tsv::split(line);
    if (fields.size() != header.size())
      throw Error(path + ": line " + std::to_string(line_no) + " has " +
                  std::to_string(fields.size()) + " fields, the header " +
                  std::to_string(header.size()));
    const double t = tsv::parse_value(fields[0], path, line_no, "time_s");
    if (std::isnan(t)) throw Error(path + ": line " + std::to_string(line_no) + ": time_s is n/a");
    check_range(range::kTimeS, t, path + ": line " + std::to_string(line_no) + ": time_s");
    if (!track.time_s.empty() && t <= track.time_s.back())
      throw Error(path + ": line " + std::to_string(line_no) + ": time_s " + tsv::shown(fields[0]) +
                  " does not increase");
    track.time_s.push_back(t);
    for (std::size_t n = 0; n < track.nodes.size(); ++n) {
      const std::string& node = track.nodes[n];
      const auto& cols = columns[node];
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k) {
        p(k) = tsv::parse_value(fields[cols[k]], path, line_no, header[cols[k]]);
        if (!std::isnan(p(k)))  // n/a: the marker was not seen
          check_range(range::kPositionM, p(k),
                      path + ": line " + std::to_string(line_no) + ", column " + header[cols[k]]);
      }
      track.positions_m[n].push_back(p);
      const auto qc = quaternion_columns.find(node);
      if (qc == quaternion_columns.end()) continue;
      Eigen::Vector4d q;  // w, x, y, z
      for (int k = 0; k < 4; ++k)
        q(k) = tsv::parse_value(fields[qc->second[k]], path, line_no, header[qc->second[k]]);
      if (q.allFinite() && std::abs(q.norm() - 1.0) > kQuaternionNormTolerance)
        throw Error(path + ": line " + std::to_string(line_no) + ": " + node +
                    "_qw.._qz have norm " + std::to_string(q.norm()) +
                    ", not a unit quaternion (order w, x, y, z)");
      if (q.hasNaN())
        q.setConstant(std::numeric_limits<double>::quiet_NaN());  // missing as a whole
      track.orientations[n].push_back(Eigen::Quaterniond(q(0), q(1), q(2), q(3)).normalized());
    }
  }
  check_read_ok(in, path);
  if (track.time_s.size() < 2) throw Error(path + ": fewer than two samples");
  return track;
}

void require_reference_nodes(const ReferenceTrack& track, const std::vector<std::string>& nodes,
                             const std::string& path) {
  for (const auto& n : nodes)
    if (track.node_index(n) < 0)
      throw Error(path + ": no columns " + n + "_x " + n + "_y " + n + "_z for node " + n +
                  ", which the rig needs");
}

ReferenceWriter::ReferenceWriter(const std::string& path, std::vector<std::string> nodes,
                                 bool with_orientation)
    : path_(path), out_(path), nodes_(nodes.size()), with_orientation_(with_orientation) {
  if (!out_) throw Error(path + ": cannot write reference");
  out_ << "time_s";
  for (const auto& n : nodes) out_ << '\t' << n << "_x\t" << n << "_y\t" << n << "_z";
  if (with_orientation_)
    for (const auto& n : nodes)
      out_ << '\t' << n << "_qw\t" << n << "_qx\t" << n << "_qy\t" << n << "_qz";
  out_ << '\n';
}

void ReferenceWriter::write(double time_s, const std::vector<Eigen::Vector3d>& p,
                            const std::vector<Eigen::Quaterniond>& q) {
  out_ << tsv::format_value(time_s, 6);
  for (std::size_t n = 0; n < nodes_; ++n)
    for (int k = 0; k < 3; ++k) out_ << '\t' << tsv::format_value(p[n](k), 7);
  if (with_orientation_)
    for (std::size_t n = 0; n < nodes_; ++n)
      out_ << '\t' << tsv::format_value(q[n].w(), 7) << '\t' << tsv::format_value(q[n].x(), 7)
           << '\t' << tsv::format_value(q[n].y(), 7) << '\t' << tsv::format_value(q[n].z(), 7);
  out_ << '\n';
}

void ReferenceWriter::close() {
  out_.close();
  if (!out_) throw Error(path_ + ": write failed");
}

}  // namespace metrack::io
