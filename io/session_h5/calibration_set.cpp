#include "io/session_h5/calibration_set.h"

#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/json_text.h"
#include "io/session_h5/h5_util.h"
#include "io/session_h5/session_time.h"
#include "io/version.h"

namespace metrack::io {

namespace {

using h5::Handle;
using json = nlohmann::json;

const char* const kWriter = "a calibration set";
// Names of the layout (docs/user/formats/calibration-set-format.md).
const char* const kAttrFormat = "format";
const char* const kSetJson = "set_json";
const char* const kCalibrationJson = "calibration_json";
const char* const kRigJson = "rig_json";
const char* const kRecordings = "recordings";
const char* const kPairs = "pairs";
const char* const kPhases = "phases_rad";
const char* const kCostCurves = "cost_curves_m2";

// NaN is not JSON: stored as null.
json number(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}
std::string g_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

std::string json_words(const json::exception& e) { return json_library_words(e.what()); }

// Per-frame series of one pair: times finite and strictly increasing, stored
// references (NaN = none at that frame) in the distance_m range.
void check_pair_series(const CalibrationSetPair& p, const std::string& g, const std::string& path) {
  for (std::size_t i = 0; i < p.time_s.size(); ++i) {
    const std::string at = path + ": /" + g + "/time_s[" + std::to_string(i) + "]";
    check_range(range::kTimeS, p.time_s[i], at);
    if (i > 0 && !(p.time_s[i] > p.time_s[i - 1]))
      throw Error(at + " = " + g_text(p.time_s[i]) +
                  " s is not after the frame before it: frame times must increase strictly");
    if (!std::isnan(p.reference_m[i]))
      check_range(range::kDistanceM, p.reference_m[i],
                  path + ": /" + g + "/reference_m[" + std::to_string(i) + "]");
  }
}

double number_of(const json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

json matrix_json(const Eigen::Matrix3d& m) {
  json rows = json::array();
  for (int i = 0; i < 3; ++i) rows.push_back({m(i, 0), m(i, 1), m(i, 2)});
  return rows;
}

Handle create_group(hid_t loc, const std::string& name, const std::string& path) {
  return h5::own_group(H5Gcreate2(loc, name.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), path,
                       "group " + name);
}

void write_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                 hid_t file_type, hid_t mem_type, const void* data, const std::string& path) {
  const std::string what = "dataset " + name;
  const Handle space = h5::own_space(
      H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), path, what);
  const Handle ds = h5::own_dataset(
      H5Dcreate2(loc, name.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
      path, what);
  hsize_t count = 1;
  for (const hsize_t d : dims) count *= d;
  if (count > 0)
    h5::check_status(H5Dwrite(ds.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data), path, what);
}

void write_doubles(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims,
                   const double* data, const std::string& path) {
  write_array(loc, name, dims, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, data, path);
}

template <typename T>
std::vector<T> read_array(hid_t loc, const std::string& name, const std::vector<hsize_t>& row_dims,
                          const h5::StoredType& want, hid_t mem_type, const std::string& path,
                          const std::string& shown) {
  hsize_t rows = 0;
  const Handle ds = h5::open_rows(loc, name.c_str(), row_dims, want, kWriter, path, &rows);
  hsize_t width = 1;
  for (const hsize_t d : row_dims) width *= d;
  std::vector<T> out(static_cast<std::size_t>(rows * width));
  if (rows > 0)
    h5::read_rows(ds.get(), 0, rows, row_dims, mem_type, out.data(), path, shown.c_str());
  return out;
}

const h5::StoredType kF64{H5T_FLOAT, 8, "float64"};
const h5::StoredType kU8{H5T_INTEGER, 1, "uint8"};

// "000", "001", ...: sorted as recorded in HDFView and h5py.
std::string recording_group_name(std::size_t recording) {
  std::string index = std::to_string(recording);
  return std::string(index.size() < 3 ? 3 - index.size() : 0, '0') + index;
}

std::string pair_group_name(std::size_t recording, const std::string& pair) {
  return std::string(kRecordings) + "/" + recording_group_name(recording) + "/" + kPairs + "/" +
         pair;
}

}  // namespace

void write_calibration_set(const std::string& path, const CalibrationSet& set) {
  const h5::QuietErrors quiet;
  const Handle fapl = h5::own_plist(H5Pcreate(H5P_FILE_ACCESS), path, "file access");
  // The 1.8 format (h5py and MATLAB of a decade ago read it), ordered links.
  h5::check_status(H5Pset_libver_bounds(fapl.get(), H5F_LIBVER_V18, H5F_LIBVER_LATEST), path,
                   "file access");
  Handle file = h5::own_file(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, fapl.get()), path,
                             "creating the calibration set");
  const hid_t f = file.get();
  const std::string created =
      set.created_utc.empty() ? session::utc_now_iso8601() : set.created_utc;

  json doc;
  doc["format"] = kCalibrationSetFormat;
  doc["software_version"] = metrack::io::version_string();
  doc["created_utc"] = created;
  doc["operator"] = set.operator_name;
  doc["notes"] = set.notes;
  doc["method"] = set.method;
  doc["max_distance_m"] = set.max_distance_m;
  doc["threads"] = set.threads;
  doc["rig_fingerprint"] = set.rig_fingerprint;
  json recs = json::array();
  for (std::size_t r = 0; r < set.recordings.size(); ++r) {
    const auto& rec = set.recordings[r];
    if (rec.role != "training" && rec.role != "validation")
      throw Error(path + ": recording " + rec.label + " has role \"" + rec.role +
                  "\" (training or validation)");
    json j;
    j["role"] = rec.role;
    j["label"] = rec.label;
    j["file_name"] = rec.file_name;
    j["sha256"] = rec.sha256;
    j["reference_file"] = rec.reference_file;
    j["reference_sha256"] = rec.reference_sha256;
    j["duration_s"] = number(rec.duration_s);
    j["subject"] = rec.subject;
    j["task"] = rec.task;
    j["reference_offset_s"] = number(rec.reference_offset_s);
    j["alignment"] = rec.alignment;
    j["correlation"] = number(rec.correlation);
    j["next_best_correlation"] = number(rec.next_best_correlation);
    json pairs = json::array();
    for (const auto& p : rec.pairs) {
      pairs.push_back({{"name", p.name},
                       {"scale", matrix_json(p.scale)},
                       {"prior_rad", matrix_json(p.prior)},
                       {"frames", p.time_s.size()}});
    }
    j["pairs"] = pairs;
    recs.push_back(j);
  }
  doc["recordings"] = recs;
  json results = json::array();
  for (const auto& row : set.results)
    results.push_back({{"role", row.role},
                       {"recording", row.recording},
                       {"pair", row.pair},
                       {"count", row.count},
                       {"mae_before_m", number(row.mae_before_m)},
                       {"mae_after_m", number(row.mae_after_m)},
                       {"rmse_before_m", number(row.rmse_before_m)},
                       {"rmse_after_m", number(row.rmse_after_m)},
                       {"bias_before_m", number(row.bias_before_m)},
                       {"bias_after_m", number(row.bias_after_m)}});
  doc["results"] = results;

  // Root attributes: what HDFView shows at a glance.
  h5::write_attr(f, kAttrFormat, std::string(kCalibrationSetFormat), path);
  h5::write_attr(f, "software_version", std::string(metrack::io::version_string()), path);
  h5::write_attr(f, "created_utc", created, path);
  h5::write_attr(f, "operator", set.operator_name, path);
  h5::write_attr(f, "method", set.method, path);
  h5::write_attr(f, "max_distance_m", set.max_distance_m, path);
  h5::write_attr(f, "rig_fingerprint", set.rig_fingerprint, path);
  h5::write_string_dataset(f, kSetJson, doc.dump(2), path);
  h5::write_string_dataset(f, kCalibrationJson, set.calibration_json, path);
  h5::write_string_dataset(f, kRigJson, set.rig_json, path);

  {
    const Handle phases = create_group(f, kPhases, path);
    for (const auto& [name, m] : set.phases_rad) {
      double rows[9];
      for (int i = 0; i < 3; ++i)
        for (int j = 0; j < 3; ++j) rows[3 * i + j] = m(i, j);
      write_doubles(phases.get(), name, {3, 3}, rows, path);
    }
  }
  {
    const Handle curves = create_group(f, kCostCurves, path);
    for (const auto& [name, c] : set.cost_curves_m2)
      write_doubles(curves.get(), name, {c.size()}, c.data(), path);
  }
  const Handle all = create_group(f, kRecordings, path);
  for (std::size_t r = 0; r < set.recordings.size(); ++r) {
    const auto& rec = set.recordings[r];
    const Handle group = create_group(all.get(), recording_group_name(r), path);
    h5::write_attr(group.get(), "role", rec.role, path);
    h5::write_attr(group.get(), "label", rec.label, path);
    h5::write_attr(group.get(), "sha256", rec.sha256, path);
    h5::write_attr(group.get(), "reference_offset_s", rec.reference_offset_s, path);
    const Handle pairs = create_group(group.get(), kPairs, path);
    for (const auto& p : rec.pairs) {
      const std::size_t n = p.time_s.size();
      if (p.ratio.size() != n || p.valid.size() != n || p.reference_m.size() != n)
        throw Error(path + ": recording " + rec.label + ", pair " + p.name +
                    ": series of unequal length");
      const Handle pg = create_group(pairs.get(), p.name, path);
      write_doubles(pg.get(), "time_s", {n}, p.time_s.data(), path);
      // std::complex<double> is two doubles (re, im): z as [N, 3, 3, 2].
      write_doubles(pg.get(), "z", {n, 3, 3, 2}, reinterpret_cast<const double*>(p.ratio.data()),
                    path);
      write_array(pg.get(), "valid", {n}, H5T_STD_U8LE, H5T_NATIVE_UINT8, p.valid.data(), path);
      write_doubles(pg.get(), "reference_m", {n}, p.reference_m.data(), path);
    }
  }
  if (file.close() < 0) h5::fail(path, "closing the calibration set");
}

CalibrationSet read_calibration_set(const std::string& path) {
  bool recovered = false;
  const Handle file = h5::open_for_reading(path, "metrack calibration set", &recovered);
  const h5::QuietErrors quiet;
  const hid_t f = file.get();
  const auto format = h5::read_string_attr(f, kAttrFormat, path);
  if (!format) throw Error(path + ": not a metrack calibration set (format attribute missing)");
  if (format->rfind(kCalibrationSetFormatPrefix, 0) != 0)
    throw Error(path + ": not a calibration set (its format is \"" + *format + "\"; expected " +
                kCalibrationSetFormat + ")");
  if (*format != kCalibrationSetFormat)
    throw Error(path + ": unsupported calibration set format \"" + *format +
                "\" (this metrack reads " + kCalibrationSetFormat + ")");
  json doc;
  try {
    doc = parse_json_text(h5::read_string_dataset(f, kSetJson, path), path + ": /set_json");
  } catch (const json::exception& e) {
    throw Error(path + ": /set_json is not JSON (" + json_words(e) + ")");
  }
  CalibrationSet set;
  try {
    set.calibration_json = h5::read_string_dataset(f, kCalibrationJson, path);
    set.rig_json = h5::read_string_dataset(f, kRigJson, path);
    set.software_version = doc.at("software_version").get<std::string>();
    set.created_utc = doc.at("created_utc").get<std::string>();
    set.operator_name = doc.at("operator").get<std::string>();
    set.notes = doc.value("notes", "");
    set.method = doc.at("method").get<std::string>();
    set.max_distance_m = doc.at("max_distance_m").get<double>();
    set.threads = doc.value("threads", 1);
    set.rig_fingerprint = doc.at("rig_fingerprint").get<std::string>();
    const json& recs = doc.at("recordings");
    for (std::size_t r = 0; r < recs.size(); ++r) {
      const json& j = recs[r];
      CalibrationSetRecording rec;
      rec.role = j.at("role").get<std::string>();
      if (rec.role != "training" && rec.role != "validation")
        throw Error(path + ": /set_json: recording " + std::to_string(r) + " has role \"" +
                    rec.role + "\"");
      rec.label = j.at("label").get<std::string>();
      rec.file_name = j.at("file_name").get<std::string>();
      rec.sha256 = j.at("sha256").get<std::string>();
      rec.reference_file = j.at("reference_file").get<std::string>();
      rec.reference_sha256 = j.at("reference_sha256").get<std::string>();
      rec.duration_s = number_of(j.at("duration_s"));
      rec.subject = j.at("subject").get<std::string>();
      rec.task = j.at("task").get<std::string>();
      rec.reference_offset_s = number_of(j.at("reference_offset_s"));
      rec.alignment = j.at("alignment").get<std::string>();
      rec.correlation = number_of(j.at("correlation"));
      rec.next_best_correlation = number_of(j.at("next_best_correlation"));
      for (const json& pj : j.at("pairs")) {
        CalibrationSetPair p;
        p.name = pj.at("name").get<std::string>();
        for (int i = 0; i < 3; ++i)
          for (int k = 0; k < 3; ++k) {
            p.scale(i, k) = pj.at("scale").at(i).at(k).get<double>();
            p.prior(i, k) = pj.at("prior_rad").at(i).at(k).get<double>();
          }
        const std::string g = pair_group_name(r, p.name);
        p.time_s =
            read_array<double>(f, g + "/time_s", {}, kF64, H5T_NATIVE_DOUBLE, path, g + "/time_s");
        const std::size_t n = p.time_s.size();
        const auto frames = pj.at("frames").get<std::size_t>();
        if (n != frames)
          h5::damaged(path, g + "/time_s has " + std::to_string(n) + " frames, /set_json says " +
                                std::to_string(frames));
        const auto z =
            read_array<double>(f, g + "/z", {3, 3, 2}, kF64, H5T_NATIVE_DOUBLE, path, g + "/z");
        p.valid = read_array<std::uint8_t>(f, g + "/valid", {}, kU8, H5T_NATIVE_UINT8, path,
                                           g + "/valid");
        p.reference_m = read_array<double>(f, g + "/reference_m", {}, kF64, H5T_NATIVE_DOUBLE, path,
                                           g + "/reference_m");
        if (z.size() != 18 * n || p.valid.size() != n || p.reference_m.size() != n)
          h5::damaged(path, g + ": z, valid and reference_m do not all have " + std::to_string(n) +
                                " frames");
        check_pair_series(p, g, path);
        p.ratio.resize(n);
        for (std::size_t i = 0; i < n; ++i)
          for (int e = 0; e < 9; ++e) p.ratio[i][e] = {z[18 * i + 2 * e], z[18 * i + 2 * e + 1]};
        rec.pairs.push_back(std::move(p));
      }
      set.recordings.push_back(std::move(rec));
    }
    for (const json& row : doc.at("results")) {
      CalibrationSetResult out;
      out.role = row.at("role").get<std::string>();
      out.recording = row.at("recording").get<std::string>();
      out.pair = row.at("pair").get<std::string>();
      out.count = row.at("count").get<std::int64_t>();
      out.mae_before_m = number_of(row.at("mae_before_m"));
      out.mae_after_m = number_of(row.at("mae_after_m"));
      out.rmse_before_m = number_of(row.at("rmse_before_m"));
      out.rmse_after_m = number_of(row.at("rmse_after_m"));
      out.bias_before_m = number_of(row.at("bias_before_m"));
      out.bias_after_m = number_of(row.at("bias_after_m"));
      set.results.push_back(out);
    }
    // The phases every pair was trained with: one 3 x 3 per pair.
    const Handle phases = h5::own_group(H5Gopen2(f, kPhases, H5P_DEFAULT), path, "/phases_rad");
    H5G_info_t info{};
    h5::check_status(H5Gget_info(phases.get(), &info), path, "/phases_rad");
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[256] = {};
      if (H5Lget_name_by_idx(phases.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                             H5P_DEFAULT) < 0)
        h5::fail(path, "/phases_rad");
      const std::string shown = std::string("/phases_rad/") + name;
      const auto v =
          read_array<double>(phases.get(), name, {3}, kF64, H5T_NATIVE_DOUBLE, path, shown);
      if (v.size() != 9) h5::damaged(path, shown + " is not 3 x 3");
      Eigen::Matrix3d m;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) m(r, c) = v[3 * r + c];
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c)
          check_range(range::kPhaseDeg, m(r, c) * 180.0 / M_PI,
                      path + ": " + shown + "[" + std::to_string(r) + "][" + std::to_string(c) +
                          "] (" + g_text(m(r, c)) + " rad, in degrees)");
      set.phases_rad[name] = m;
    }
    // Every pair trained on has its phases: a pair without them would be
    // dropped from every calibration trained on the set.
    for (const auto& rec : set.recordings)
      for (const auto& p : rec.pairs)
        if (!set.phases_rad.count(p.name))
          throw Error(path + ": /phases_rad/" + p.name + " is missing (recording \"" + rec.label +
                      "\" holds pair " + p.name + "; a damaged or edited set)");
    const Handle curves =
        h5::own_group(H5Gopen2(f, kCostCurves, H5P_DEFAULT), path, "/cost_curves_m2");
    h5::check_status(H5Gget_info(curves.get(), &info), path, "/cost_curves_m2");
    for (hsize_t i = 0; i < info.nlinks; ++i) {
      char name[256] = {};
      if (H5Lget_name_by_idx(curves.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, name, sizeof name,
                             H5P_DEFAULT) < 0)
        h5::fail(path, "/cost_curves_m2");
      set.cost_curves_m2[name] = read_array<double>(curves.get(), name, {}, kF64, H5T_NATIVE_DOUBLE,
                                                    path, std::string("/cost_curves_m2/") + name);
    }
  } catch (const json::exception& e) {
    throw Error(path + ": /set_json does not describe a metrack calibration set (" +
                json_words(e) + ")");
  }
  return set;
}

bool is_calibration_set(const std::string& path) {
  try {
    bool recovered = false;
    const Handle file = h5::open_for_reading(path, "metrack calibration set", &recovered);
    const h5::QuietErrors quiet;
    const auto format = h5::read_string_attr(file.get(), kAttrFormat, path);
    return format && format->rfind(kCalibrationSetFormatPrefix, 0) == 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace metrack::io
