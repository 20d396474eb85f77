#include "io/session_h5/session_reference.h"

#include <cmath>

#include "core/error.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_format.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {
namespace {

using h5::Handle;

void write_vector(hid_t file, const char* name, const std::vector<double>& v, const std::string& path) {
  const hsize_t n = v.size();
  const Handle space = h5::own_space(H5Screate_simple(1, &n, nullptr), path, name);
  const Handle ds = h5::own_dataset(
      H5Dcreate2(file, name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), path, name);
  if (n > 0) h5::check_status(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), path, name);
}

std::vector<double> read_vector(hid_t file, const char* name, const std::string& path) {
  hsize_t rows = 0;
  const Handle ds = h5::open_rows(file, name, {}, {H5T_FLOAT, 8, "float64"}, "metrack", path, &rows);
  std::vector<double> v(rows);
  if (rows > 0) h5::read_rows(ds.get(), 0, rows, {}, H5T_NATIVE_DOUBLE, v.data(), path, name);
  return v;
}

}  // namespace

void store_lsl_reference(const std::string& path, const std::vector<std::vector<double>>& reference_m,
                         const SessionLslReference& info) {
  std::int64_t frames = 0;
  std::size_t pairs = 0;
  {
    const SessionReader reader(path);  // the checks of every reader; closed again at once
    if (!reader.closed_cleanly()) throw Error(path + ": not closed cleanly: its reference stays as it is");
    frames = reader.frame_count();
    pairs = static_cast<std::size_t>(reader.layout().pairs());
  }
  if (reference_m.size() != pairs) throw Error(path + ": a reference of another number of pairs");
  for (const auto& p : reference_m)
    if (static_cast<std::int64_t>(p.size()) != frames) throw Error(path + ": a reference of another number of frames");
  if (info.offset_time_s.size() != info.offset_s.size()) throw Error(path + ": clock offsets of unequal lengths");
  const h5::QuietErrors quiet;
  Handle file = h5::own_file(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), path, "open for the LSL reference");
  if (h5::link_exists(file.get(), session::kLslReferenceGroup))
    throw Error(path + ": already has " + session::kLslReferenceGroup);
  {
    std::vector<double> rows(static_cast<std::size_t>(frames) * pairs);
    for (std::size_t p = 0; p < pairs; ++p)
      for (std::int64_t f = 0; f < frames; ++f) rows[static_cast<std::size_t>(f) * pairs + p] = reference_m[p][static_cast<std::size_t>(f)];
    const Handle ds = h5::own_dataset(H5Dopen2(file.get(), session::kReferenceDistance, H5P_DEFAULT), path,
                                      session::kReferenceDistance);
    const std::vector<hsize_t> dims = h5::dims_of(ds.get(), path, session::kReferenceDistance);
    if (dims.size() != 2 || dims[0] < static_cast<hsize_t>(frames) || dims[1] != pairs)
      throw Error(path + ": " + session::kReferenceDistance + " has the shape " + h5::shape_text(dims));
    const hsize_t start[2] = {0, 0}, count[2] = {static_cast<hsize_t>(frames), pairs};
    const Handle fspace = h5::own_space(H5Dget_space(ds.get()), path, "dataspace");
    h5::check_status(H5Sselect_hyperslab(fspace.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), path, "selection");
    const Handle mspace = h5::own_space(H5Screate_simple(2, count, nullptr), path, "dataspace");
    if (frames > 0)
      h5::check_status(H5Dwrite(ds.get(), H5T_NATIVE_DOUBLE, mspace.get(), fspace.get(), H5P_DEFAULT, rows.data()),
                       path, std::string("write ") + session::kReferenceDistance);
  }
  {
  const Handle group = h5::own_group(
      H5Gcreate2(file.get(), session::kLslReferenceGroup, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), path,
      session::kLslReferenceGroup);
  h5::write_attr(group.get(), "stream_name", info.stream_name, path);
  h5::write_attr(group.get(), "source_id", info.source_id, path);
  h5::write_attr(group.get(), "hostname", info.hostname, path);
  h5::write_attr(group.get(), "uid", info.uid, path);
  h5::write_attr(group.get(), "mapping", info.mapping, path);
  h5::write_attr(group.get(), "dropped", info.dropped, path);
  h5::write_attr(group.get(), "session_start_lsl_s", info.session_start_lsl_s, path);
  h5::write_attr(group.get(), "samples", info.samples, path);
  }
  write_vector(file.get(), session::kLslOffsetTime, info.offset_time_s, path);
  write_vector(file.get(), session::kLslOffset, info.offset_s, path);
  h5::check_status(file.close(), path, "close after the LSL reference");
}

std::optional<SessionLslReference> read_lsl_reference(const std::string& path) {
  bool recovered = false;
  const Handle file = h5::open_for_reading(path, "a metrack session", &recovered);
  const h5::QuietErrors quiet;
  if (!h5::link_exists(file.get(), session::kLslReferenceGroup)) return std::nullopt;
  const Handle group = h5::own_group(H5Gopen2(file.get(), session::kLslReferenceGroup, H5P_DEFAULT), path,
                                     session::kLslReferenceGroup);
  SessionLslReference r;
  const auto text = [&](const char* name) {
    return h5::read_string_attr(group.get(), name, path).value_or("");
  };
  r.stream_name = text("stream_name");
  r.source_id = text("source_id");
  r.hostname = text("hostname");
  r.uid = text("uid");
  r.mapping = text("mapping");
  r.dropped = text("dropped");
  r.session_start_lsl_s = h5::read_double_attr(group.get(), "session_start_lsl_s", path);
  r.samples = h5::read_int_attr(group.get(), "samples", path);
  r.offset_time_s = read_vector(file.get(), session::kLslOffsetTime, path);
  r.offset_s = read_vector(file.get(), session::kLslOffset, path);
  if (r.offset_s.size() != r.offset_time_s.size())
    throw Error(path + ": " + session::kLslOffset + " and " + session::kLslOffsetTime + " differ in length");
  for (double v : r.offset_s)
    if (!std::isfinite(v)) throw Error(path + ": " + session::kLslOffset + " holds a value that is not finite");
  if (!std::isfinite(r.session_start_lsl_s))
    throw Error(path + ": " + session::kLslReferenceGroup + " session_start_lsl_s is not finite");
  return r;
}

}  // namespace metrack::io
