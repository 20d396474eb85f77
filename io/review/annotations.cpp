#include "io/review/annotations.h"

#include <cmath>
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
#include "io/session_h5/session_time.h"

namespace metrack::io {

namespace {

constexpr const char* kFormat = "metrack-annotations/1";
// An annotation takes about 200 bytes: 16 MB hold some 80,000 of them. A
// larger "sidecar" is the wrong file and is not read in.
constexpr std::size_t kMaxSidecarBytes = std::size_t{16} << 20;

std::string one_line(std::string text) {
  for (char& c : text)
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  const auto first = text.find_first_not_of(' ');
  if (first == std::string::npos) return {};
  return text.substr(first, text.find_last_not_of(' ') - first + 1);
}

std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

struct Sidecar {
  SidecarSession session;
  std::vector<Annotation> annotations;
};

// nullopt-like: false when there is no sidecar. Anything of that name that
// is not a regular file of at most kMaxSidecarBytes (a folder, a FIFO, a
// symlink to a device or to nothing) is refused by name (io/input_file.h).
bool read_sidecar(const std::string& path, Sidecar& out) {
  std::error_code ec;
  if (!std::filesystem::exists(std::filesystem::symlink_status(path, ec))) return false;
  const std::string text = read_text_input(path, "annotations", kMaxSidecarBytes);
  const nlohmann::json doc = parse_json_text(text, path);
  const JsonReader r(path);
  out.session = read_sidecar_envelope(doc, r, kFormat);
  const nlohmann::json& list = r.array(doc, "", "annotations");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string at = JsonReader::index("annotations", i);
    const nlohmann::json& a = list[i];
    if (!a.is_object()) r.fail(at, "expected an object");
    Annotation x;
    x.onset_s = r.number(a, at, "onset_s");
    x.duration_s = r.number_or(a, at, "duration_s", 0.0);
    x.label = r.text(a, at, "label");
    x.author = r.text_or(a, at, "author");
    x.created_utc = r.text_or(a, at, "created_utc");
    // Times within a session: 0 to a week (core/plausible_range.h, duration_s).
    const double week_s = range::kDurationS.max;
    if (!(x.onset_s >= 0.0 && x.onset_s <= week_s))
      r.fail(at + ".onset_s", format_number(x.onset_s) + " s is outside [0, " +
                                  format_number(week_s) + "] s (a time within a session)");
    if (!(x.duration_s >= 0.0 && x.duration_s <= week_s))
      r.fail(at + ".duration_s", format_number(x.duration_s) + " s is outside [0, " +
                                     format_number(week_s) + "] s");
    out.annotations.push_back(std::move(x));
  }
  return true;
}

void check_belongs(const Sidecar& s, const std::string& sidecar_path,
                   const std::string& session_path, const std::string& created_utc) {
  check_sidecar_belongs(s.session, sidecar_path, session_path, created_utc, "annotations",
                        "annotate this session");
}

}  // namespace

std::string annotations_path(const std::string& session_path) {
  return session_path + ".annotations.json";
}

std::vector<Annotation> read_annotations(const std::string& session_path,
                                         const std::string& session_created_utc) {
  const std::string path = annotations_path(session_path);
  Sidecar s;
  if (!read_sidecar(path, s)) return {};
  check_belongs(s, path, session_path, session_created_utc);
  return s.annotations;
}

Annotation append_annotation(const std::string& session_path,
                             const std::string& session_created_utc, Annotation a) {
  const std::string path = annotations_path(session_path);
  a.label = one_line(a.label);
  a.author = one_line(a.author);
  if (a.label.empty()) throw Error(path + ": an annotation needs a text");
  if (!std::isfinite(a.onset_s) || a.onset_s < 0.0)
    throw Error(path + ": an annotation's time must be a number of seconds >= 0");
  if (!std::isfinite(a.duration_s) || a.duration_s < 0.0)
    throw Error(path + ": an annotation's duration must be a number of seconds >= 0");
  if (a.created_utc.empty()) a.created_utc = session::utc_now_iso8601();
  const SidecarLock lock(path);  // until the new sidecar is in place
  Sidecar s;
  if (read_sidecar(path, s)) {
    check_belongs(s, path, session_path, session_created_utc);
  } else {
    s.session.created_utc = session_created_utc;
  }
  s.session.file = file_name(session_path);
  s.annotations.push_back(a);

  nlohmann::ordered_json doc = sidecar_envelope_json(kFormat, s.session);
  nlohmann::ordered_json list = nlohmann::ordered_json::array();
  for (const Annotation& x : s.annotations)
    list.push_back({{"onset_s", x.onset_s},
                    {"duration_s", x.duration_s},
                    {"label", x.label},
                    {"author", x.author},
                    {"created_utc", x.created_utc}});
  doc["annotations"] = std::move(list);
  // The sidecar is the one file metrack updates in place of an earlier
  // version of itself (append-only, see the header); the session is an
  // input it can never replace.
  OutputFile out(path, {session_path}, true, FileKind::kJson, "the annotations");
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    f << doc.dump(2) << '\n';
    if (!f.flush()) throw Error(path + ": cannot be written");
  }
  out.commit();
  return a;
}

}  // namespace metrack::io
