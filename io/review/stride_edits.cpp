#include "io/review/stride_edits.h"

#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/plausible_range.h"
#include "io/input_file.h"
#include "io/json_reader.h"
#include "io/number_text.h"
#include "io/output_file.h"
#include "io/review/sidecar_envelope.h"
#include "io/review/sidecar_lock.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_time.h"

namespace metrack::io {

namespace {

constexpr const char* kFormat = "metrack-stride-edits/1";
// An edit takes about 150 bytes: 16 MB hold some 100,000. A larger "sidecar" is the wrong file.
constexpr std::size_t kMaxSidecarBytes = std::size_t{16} << 20;

struct Sidecar {
  SidecarSession session;
  std::vector<StoredStrideEdit> edits;
};

bool read_sidecar(const std::string& path, Sidecar& out) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return false;
  const std::string text = read_text_input(path, "stride event edits", kMaxSidecarBytes);
  const nlohmann::json doc = parse_json_text(text, path);
  const JsonReader r(path);
  out.session = read_sidecar_envelope(doc, r, kFormat);
  const nlohmann::json& list = r.array(doc, "", "edits");
  // Times within a session: at most a week either side of its first sample (a session's
  // first frame can end a few milliseconds before it; core/plausible_range.h, duration_s).
  const double week_s = range::kDurationS.max;
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = JsonReader::index("edits", i);
    const nlohmann::json& e = list[i];
    if (!e.is_object()) r.fail(at, "expected an object");
    StoredStrideEdit x;
    try {
      x.leg = gait::leg_from_string(r.text(e, at, "leg"));
    } catch (const Error& err) {
      r.fail(at + ".leg", err.what());
    }
    try {
      x.edit.kind = gait::stride_edit_kind_from_string(r.text(e, at, "edit"));
    } catch (const Error& err) {
      r.fail(at + ".edit", err.what());
    }
    x.edit.time_s = r.number(e, at, "time_s");
    if (x.edit.kind == gait::StrideEditKind::kMove) x.edit.to_s = r.number(e, at, "to_s");
    x.author = r.text_or(e, at, "author");
    x.created_utc = r.text_or(e, at, "created_utc");
    for (const auto& [key, v] : {std::pair{"time_s", x.edit.time_s}, {"to_s", x.edit.to_s}})
      if (!(v >= -week_s && v <= week_s))
        r.fail(at + "." + key, format_number(v) + " s is outside [-" + format_number(week_s) +
                                   ", " + format_number(week_s) + "] s (a time within a session)");
    out.edits.push_back(std::move(x));
  }
  return true;
}

void check_belongs(const Sidecar& s, const std::string& sidecar_path,
                   const std::string& session_path, const std::string& created_utc) {
  check_sidecar_belongs(s.session, sidecar_path, session_path, created_utc, "stride event edits",
                        "edit this session");
}

// The sidecar under the lock: read (or started), changed by `change`, written back.
template <typename Change>
void rewrite(const std::string& session_path, const std::string& created_utc, Change change) {
  const std::string path = stride_edits_path(session_path);
  const SidecarLock lock(path);  // until the new sidecar is in place
  Sidecar s;
  if (read_sidecar(path, s))
    check_belongs(s, path, session_path, created_utc);
  else
    s.session.created_utc = created_utc;
  s.session.file = std::filesystem::path(session_path).filename().string();
  if (!change(s.edits)) return;

  nlohmann::ordered_json doc = sidecar_envelope_json(kFormat, s.session);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const StoredStrideEdit& x : s.edits) {
    nlohmann::ordered_json e = {{"leg", gait::to_string(x.leg)},
                                {"edit", gait::to_string(x.edit.kind)},
                                {"time_s", x.edit.time_s}};
    if (x.edit.kind == gait::StrideEditKind::kMove) e["to_s"] = x.edit.to_s;
    e["author"] = x.author;
    e["created_utc"] = x.created_utc;
    list.push_back(std::move(e));
  }
  doc["edits"] = std::move(list);
  // The sidecar replaces an earlier version of itself; the session is an input it can
  // never replace.
  OutputFile out(path, {session_path}, true, FileKind::kJson, "the stride event edits");
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f << doc.dump(2) << '\n';
    if (!f.flush()) throw Error(path + ": cannot be written");
  }
  out.commit();
}

}  // namespace

std::string stride_edits_path(const std::string& session_path) {
  return session_path + ".stride-edits.json";
}

std::vector<StoredStrideEdit> read_stride_edits(const std::string& session_path,
                                                const std::string& session_created_utc) {
  const std::string path = stride_edits_path(session_path);
  Sidecar s;
  if (!read_sidecar(path, s)) return {};
  check_belongs(s, path, session_path, session_created_utc);
  return s.edits;
}

std::vector<StoredStrideEdit> append_stride_edits(const std::string& session_path,
                                                  const std::string& session_created_utc,
                                                  std::vector<StoredStrideEdit> edits,
                                                  double start_s, double end_s) {
  const std::string path = stride_edits_path(session_path);
  const std::string now = session::utc_now_iso8601();
  for (StoredStrideEdit& e : edits) {
    try {
      gait::check_stride_edit(e.edit, start_s, end_s);
    } catch (const Error& err) {
      throw Error(path + ": " + gait::to_string(e.leg) + " leg: " + err.what());
    }
    if (e.created_utc.empty()) e.created_utc = now;
  }
  if (edits.empty()) return edits;
  rewrite(session_path, session_created_utc, [&](std::vector<StoredStrideEdit>& all) {
    all.insert(all.end(), edits.begin(), edits.end());
    return true;
  });
  return edits;
}

std::vector<StoredStrideEdit> remove_last_stride_edits(const std::string& session_path,
                                                       const std::string& session_created_utc,
                                                       std::size_t count) {
  std::vector<StoredStrideEdit> taken;
  if (count == 0 || read_stride_edits(session_path, session_created_utc).empty()) return taken;
  rewrite(session_path, session_created_utc, [&](std::vector<StoredStrideEdit>& all) {
    const std::size_t n = std::min(count, all.size());
    taken.assign(all.end() - static_cast<std::ptrdiff_t>(n), all.end());
    all.resize(all.size() - n);
    return n > 0;
  });
  return taken;
}

std::array<std::vector<gait::StrideEdit>, 2> stride_edits_by_leg(
    const std::vector<StoredStrideEdit>& edits) {
  std::array<std::vector<gait::StrideEdit>, 2> out;
  for (const StoredStrideEdit& e : edits)
    out[static_cast<std::size_t>(gait::index(e.leg))].push_back(e.edit);
  return out;
}

std::pair<double, double> session_time_span(const SessionReader& reader) {
  const std::int64_t n = reader.frame_count();
  if (n <= 0) throw Error(reader.path() + ": has no frames");
  const SessionWindow first = reader.read_frames(0, 1), last = reader.read_frames(n - 1, 1);
  if (first.time_s.empty() || last.time_s.empty()) throw Error(reader.path() + ": has no frames");
  return {first.time_s.front(), last.time_s.back()};
}

}  // namespace metrack::io
