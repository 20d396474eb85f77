#include "io/reference_tsv.h"

#include <cmath>
#include <limits>
#include <map>

#include "core/error.h"
#include "io/tsv.h"

namespace metrack::io {

ReferenceTrack read_reference_tsv(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(path + ": cannot open reference");
  std::string line;
  if (!std::getline(in, line)) throw Error(path + ": empty reference file");
  const auto header = tsv::split(line);
  if (header.empty() || header[0] != "time_s")
    throw Error(path + ": the first column must be time_s, found \"" +
                (header.empty() ? "" : header[0]) + "\"");
  ReferenceTrack track;
  // node -> column of x, y, z
  std::map<std::string, std::array<int, 3>> columns;
  std::vector<std::string> order;
  for (std::size_t c = 1; c < header.size(); ++c) {
    const std::string& h = header[c];
    const auto us = h.rfind('_');
    if (us == std::string::npos) continue;  // unknown extra column: ignored
    const std::string node = h.substr(0, us), comp = h.substr(us + 1);
    const int k = comp == "x" ? 0 : comp == "y" ? 1 : comp == "z" ? 2 : -1;
    if (k < 0) continue;  // quaternions and other extras
    auto [it, fresh] = columns.emplace(node, std::array<int, 3>{-1, -1, -1});
    if (fresh) order.push_back(node);
    it->second[k] = static_cast<int>(c);
  }
  for (const auto& node : order) {
    const auto& cols = columns[node];
    for (int k = 0; k < 3; ++k)
      if (cols[k] < 0)
        throw Error(path + ": node " + node + " has no column " + node + "_" + "xyz"[k]);
    track.nodes.push_back(node);
  }
  track.positions_m.resize(track.nodes.size());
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
    if (!track.time_s.empty() && t <= track.time_s.back())
      throw Error(path + ": line " + std::to_string(line_no) + ": time_s " + fields[0] +
                  " does not increase");
    track.time_s.push_back(t);
    for (std::size_t n = 0; n < track.nodes.size(); ++n) {
      const auto& cols = columns[track.nodes[n]];
      Eigen::Vector3d p;
      for (int k = 0; k < 3; ++k)
        p(k) = tsv::parse_value(fields[cols[k]], path, line_no, header[cols[k]]);
      track.positions_m[n].push_back(p);
    }
  }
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
    for (const auto& n : nodes) out_ << '\t' << n << "_qw\t" << n << "_qx\t" << n << "_qy\t" << n << "_qz";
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
