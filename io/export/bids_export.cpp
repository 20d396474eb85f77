#include "io/export/bids_export.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "io/output_file.h"
#include "io/review/annotations.h"
#include "io/rig_json.h"
#include "io/session_h5/session_types.h"
#include "io/version.h"

namespace metrack::io {

namespace fs = std::filesystem;
using nlohmann::ordered_json;

namespace {

constexpr const char* kBidsVersion = "1.9.0";
constexpr const char* kMeTracksys = "me";
constexpr const char* kOpticalTracksys = "optical";

bool is_label(const std::string& s) {
  return !s.empty() && std::all_of(s.begin(), s.end(),
                                   [](unsigned char c) { return c < 128 && std::isalnum(c); });
}

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

// A TSV cell: BIDS TSVs have no quoting, so a tab or line break inside a
// label would split the row; empty text is the missing value.
std::string tsv_cell(const std::string& text) {
  std::string out = text;
  for (char& c : out)
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  return out.empty() ? "n/a" : out;
}

// "2024-05-01T12:34:56.789Z" + offset -> "2024-05-01T12:34:56.811667Z" (BIDS
// acq_time: YYYY-MM-DDThh:mm:ss[.000000][Z]); nullopt when `iso` is not a UTC
// ISO-8601 time.
std::optional<std::string> acq_time(const std::string& iso, double offset_s) {
  int year = 0, month = 0, day = 0, hour = 0, minute = 0, second = 0, used = 0;
  if (std::sscanf(iso.c_str(), "%4d-%2d-%2dT%2d:%2d:%2d%n", &year, &month, &day, &hour, &minute,
                  &second, &used) != 6)
    return std::nullopt;
  std::size_t pos = static_cast<std::size_t>(used);
  double fraction_s = 0.0;
  if (pos < iso.size() && iso[pos] == '.') {
    double scale = 0.1;
    for (++pos; pos < iso.size() && std::isdigit(static_cast<unsigned char>(iso[pos])); ++pos) {
      fraction_s += scale * (iso[pos] - '0');
      scale /= 10.0;
    }
  }
  if (iso.substr(pos) != "Z") return std::nullopt;  // metrack writes UTC with Z
  std::tm tm{};
  tm.tm_year = year - 1900;
  tm.tm_mon = month - 1;
  tm.tm_mday = day;
  tm.tm_hour = hour;
  tm.tm_min = minute;
  tm.tm_sec = second;
  const std::time_t base = timegm(&tm);
  if (base == static_cast<std::time_t>(-1)) return std::nullopt;
  const long long total_us =
      static_cast<long long>(base) * 1000000LL + std::llround((fraction_s + offset_s) * 1e6);
  const std::time_t whole = static_cast<std::time_t>(total_us / 1000000LL);
  const long long us = total_us % 1000000LL;
  std::tm out{};
  if (!gmtime_r(&whole, &out)) return std::nullopt;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d.%06lldZ", out.tm_year + 1900,
                out.tm_mon + 1, out.tm_mday, out.tm_hour, out.tm_min, out.tm_sec, us);
  return std::string(buf);
}

struct PlannedFile {
  std::string rel;  // relative to out_dir, '/' separated
  std::string text;
  FileKind kind = FileKind::kAny;
};

// One session, read, checked and labelled; its files rendered.
struct Planned {
  const BidsSessionInput* input = nullptr;
  std::size_t index = 0;                    // in options.sessions
  std::shared_ptr<const SessionData> data;  // the input's, or read here
  std::string subject, session, task, task_name;
};

std::string json_text(const ordered_json& j) {
  return j.dump(2) + "\n";
}

// "A0-S0" -> "distance of A0 (right shank) to S0 (left thigh)" from the
// session's rig; the bare pair name when the rig has no placements.
std::vector<std::string> pair_descriptions(const SessionData& s, const std::string& path) {
  std::map<std::string, std::string> placement;
  try {
    const Rig rig = parse_rig(s.layout.rig_json, path + ": /rig_json");
    for (const auto& a : rig.actuators) placement[a.name] = a.placement;
    for (const auto& n : rig.sensors) placement[n.name] = n.placement;
  } catch (const Error&) {
    // The reader cross-checked pair_names against the rig already; without
    // placements the descriptions just name the nodes.
  }
  std::vector<std::string> out;
  for (const auto& pair : s.layout.pair_names) {
    const auto dash = pair.find('-');
    const auto node = [&](const std::string& name) {
      const auto it = placement.find(name);
      return it == placement.end() || it->second.empty() ? name : name + " (" + it->second + ")";
    };
    if (dash == std::string::npos) {
      out.push_back("distance of pair " + pair);
    } else {
      out.push_back("distance of actuator " + node(pair.substr(0, dash)) + " to sensor " +
                    node(pair.substr(dash + 1)));
    }
  }
  return out;
}

std::string tsv_line(const std::vector<std::string>& cells) {
  std::string out;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) out += '\t';
    out += cells[i];
  }
  return out + '\n';
}

// _motion.tsv: no header (Motion-BIDS); latency (s after the first row), then
// one distance per pair; n/a where there is none.
// The extra channels (BidsSessionInput::extra_channels) follow the pairs in
// the magnetoelectric file.
std::string motion_tsv(const SessionData& s, bool reference, const std::vector<BidsChannel>& extra) {
  std::string text;
  const double t0 = s.time_s.front();
  for (std::int64_t f = 0; f < s.frame_count(); ++f) {
    text += format_number(s.time_s[f] - t0);
    for (std::size_t p = 0; p < s.layout.pair_names.size(); ++p) {
      const double v = reference ? s.reference_distance_m[p][f]
                                 : (s.reason[p][f] == 0 ? s.distance_m[p][f] : NAN);
      text += '\t';
      text += format_number(v);
    }
    if (!reference)
      for (const BidsChannel& c : extra) {
        text += '\t';
        text += format_number(c.values[static_cast<std::size_t>(f)]);
      }
    text += '\n';
  }
  return text;
}

std::string channels_tsv(const SessionData& s, const std::vector<std::string>& descriptions,
                         bool reference, const std::vector<BidsChannel>& extra) {
  std::string text = tsv_line(
      {"name", "component", "type", "tracked_point", "units", "sampling_frequency", "description"});
  const std::string fs_hz = format_number(s.layout.sample_rate_hz / s.layout.frame_size);
  text += tsv_line({"latency", "n/a", "LATENCY", "n/a", "s", fs_hz,
                    "time of the sample after the first row of the file"});
  for (std::size_t p = 0; p < s.layout.pair_names.size(); ++p) {
    const std::string& pair = s.layout.pair_names[p];
    text += tsv_line(
        {pair, "n/a", "MISC", pair, "m", fs_hz,
         tsv_cell((reference ? "optical reference " : "magnetoelectric ") + descriptions[p] +
                  (reference ? ", interpolated to the magnetoelectric frames" : ""))});
  }
  if (!reference)
    for (const BidsChannel& c : extra)
      text += tsv_line({c.name, c.component, c.type, tsv_cell(c.tracked_point), c.units, fs_hz,
                        tsv_cell(c.description)});
  return text;
}

ordered_json motion_json(const Planned& pl, bool reference) {
  const SessionData& s = *pl.data;
  const double rate_hz = s.layout.sample_rate_hz / s.layout.frame_size;
  const int pairs = s.layout.pairs();
  ordered_json j;
  j["TaskName"] = pl.task_name;
  j["SamplingFrequency"] = rate_hz;
  if (reference) {
    j["TrackingSystemName"] =
        "optical motion capture (the session's reference distances, computed from the tracked "
        "node positions and interpolated to the magnetoelectric frame times by metrack)";
  } else {
    j["TrackingSystemName"] =
        "metrack magnetoelectric distance tracking (coil actuators and magnetoelectric sensor "
        "arrays, one distance per actuator-sensor pair)";
    j["Manufacturer"] = "metrack (custom magnetoelectric rig)";
    j["SoftwareVersions"] =
        "metrack " + (s.metadata.software_version.empty() ? std::string("unknown")
                                                          : s.metadata.software_version);
  }
  j["RecordingType"] = "continuous";
  j["RecordingDuration"] = s.time_s.back() - s.time_s.front() + 1.0 / rate_hz;
  j["MissingValues"] = "n/a";
  // Extra channels (magnetoelectric file only): their own tracked points and
  // a count per channel type (JNTANGChannelCount, ...).
  std::set<std::string> points;
  std::map<std::string, int> by_type;
  if (!reference)
    for (const BidsChannel& c : pl.input->extra_channels) {
      points.insert(c.tracked_point);
      ++by_type[c.type];
    }
  j["TrackedPointsCount"] = pairs + static_cast<int>(points.size());
  j["LATENCYChannelCount"] = 1;
  j["MISCChannelCount"] = pairs + (by_type.count("MISC") ? by_type["MISC"] : 0);
  for (const auto& [type, n] : by_type)
    if (type != "MISC") j[type + "ChannelCount"] = n;
  return j;
}

std::vector<PlannedFile> session_files(const Planned& pl, const std::vector<BidsEvent>& extra,
                                       std::vector<std::string>& warnings) {
  const SessionData& s = *pl.data;
  const std::string& path = pl.input->session_path;
  const std::string prefix = "sub-" + pl.subject + "_ses-" + pl.session;
  const std::string folder = "sub-" + pl.subject + "/ses-" + pl.session;
  const std::string stem = prefix + "_task-" + pl.task;
  const auto descriptions = pair_descriptions(s, path);
  std::vector<PlannedFile> files;
  std::vector<std::string> scans;  // the motion files, relative to the session folder

  const bool reference = has_reference(s);
  for (const bool ref : {false, true}) {
    if (ref && !reference) continue;
    const std::string base = stem + "_tracksys-" + (ref ? kOpticalTracksys : kMeTracksys);
    files.push_back(
        {folder + "/motion/" + base + "_motion.tsv", motion_tsv(s, ref, pl.input->extra_channels),
         FileKind::kTsv});
    files.push_back({folder + "/motion/" + base + "_motion.json", json_text(motion_json(pl, ref)),
                     FileKind::kJson});
    files.push_back({folder + "/motion/" + base + "_channels.tsv",
                     channels_tsv(s, descriptions, ref, pl.input->extra_channels), FileKind::kTsv});
    scans.push_back("motion/" + base + "_motion.tsv");
  }

  // Events: the session's own (instants) and the caller's, in onset order.
  struct Row {
    double onset_s, duration_s;
    std::string trial_type;
  };
  std::vector<Row> rows;
  const double t0 = s.time_s.front();
  for (const auto& e : s.events) {
    if (!std::isfinite(e.time_s))
      throw Error(path + ": event \"" + e.label + "\" has time " + format_number(e.time_s) +
                  " (a damaged session)");
    rows.push_back({e.time_s - t0, 0.0, e.label});
  }
  for (const auto& e : extra) {
    if (!std::isfinite(e.onset_s) || !(std::isfinite(e.duration_s) && e.duration_s >= 0.0))
      throw Error(path + ": extra event \"" + e.trial_type + "\": onset " +
                  format_number(e.onset_s) + " s, duration " + format_number(e.duration_s) +
                  " s (need a finite onset and a duration >= 0)");
    rows.push_back({e.onset_s - t0, e.duration_s, e.trial_type});
  }
  std::stable_sort(rows.begin(), rows.end(),
                   [](const Row& a, const Row& b) { return a.onset_s < b.onset_s; });
  // Every session gets an events file, empty but for its header when there
  // are none: one layout for all subjects (the validator flags subjects whose
  // files differ, INCONSISTENT_SUBJECTS).
  {
    std::string text = tsv_line({"onset", "duration", "trial_type"});
    for (const auto& r : rows)
      text +=
          tsv_line({format_number(r.onset_s), format_number(r.duration_s), tsv_cell(r.trial_type)});
    files.push_back({folder + "/motion/" + stem + "_events.tsv", text, FileKind::kTsv});
    ordered_json j;
    j["onset"] = {
        {"Description", "time of the event after the first sample of the task's _motion.tsv files"},
        {"Units", "s"}};
    j["duration"] = {{"Description", "duration of the event, 0 for an instant"}, {"Units", "s"}};
    j["trial_type"] = {{"Description",
                        "the event's label: events marked during the recording (metrack session "
                        "events) and events added at export (e.g. gait events)"}};
    files.push_back({folder + "/motion/" + stem + "_events.json", json_text(j), FileKind::kJson});
  }

  // _scans.tsv: when each motion file's first row was taken.
  std::string acq = "n/a";
  if (const auto t = acq_time(s.metadata.start_time_utc, t0)) {
    acq = *t;
  } else {
    warnings.push_back(path + ": start time \"" + s.metadata.start_time_utc +
                       "\" is not an ISO-8601 UTC time; acq_time is n/a");
  }
  std::string text = tsv_line({"filename", "acq_time"});
  for (const auto& f : scans) text += tsv_line({f, acq});
  files.push_back({folder + "/" + prefix + "_scans.tsv", text, FileKind::kTsv});
  return files;
}

// Folders the export created, removed again (when empty) unless released: a
// refused export leaves the tree as it found it.
class CreatedFolders {
 public:
  ~CreatedFolders() {
    if (released_) return;
    std::error_code ec;
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) fs::remove(*it, ec);  // only if empty
  }
  void make(const fs::path& dir) {
    std::vector<fs::path> missing;
    for (fs::path p = dir; !p.empty() && !fs::exists(p); p = p.parent_path()) {
      missing.push_back(p);
      if (p == p.parent_path()) break;
    }
    std::error_code ec;
    for (auto it = missing.rbegin(); it != missing.rend(); ++it) {
      if (!fs::create_directory(*it, ec) && ec)
        throw Error(it->string() + ": cannot create the folder (" + ec.message() + ")");
      made_.push_back(*it);
    }
    if (!fs::is_directory(dir)) throw Error(dir.string() + ": is a file, expected a folder");
  }
  void release() { released_ = true; }

 private:
  std::vector<fs::path> made_;
  bool released_ = false;
};

// The knee angles of both legs as JNTANG channels (docs/dev/knee-angles.md).
std::vector<BidsChannel> knee_angle_channels(const GaitJobResult& r) {
  std::vector<BidsChannel> out;
  const std::string ref = "referred to the static trial " + r.static_trial->path +
                          " (joint coordinate system, Grood & Suntay 1983)";
  for (const gait::LegKneeAngles& leg : r.knee_angles.legs) {
    const std::string side = gait::to_string(leg.leg);
    const std::string pair = r.knee_pairs.names[static_cast<std::size_t>(gait::index(leg.leg))];
    const auto add = [&](const std::string& angle, const std::string& sign,
                         const std::vector<double>& v) {
      out.push_back({"knee_" + angle + "_" + side, "JNTANG", "n/a", side + " knee", "deg",
                     side + " knee " + sign + " from the pose of pair " + pair + ", " + ref, v});
    };
    add("flexion", "flexion (+) / extension", leg.flexion_deg);
    add("adduction", "adduction, varus (+) / abduction", leg.adduction_deg);
    add("rotation", "internal (+) / external rotation", leg.internal_rotation_deg);
  }
  return out;
}

}  // namespace

std::string bids_label(const std::string& text) {
  const auto ascii_alnum = [](unsigned char c) { return c < 128 && std::isalnum(c) != 0; };
  const auto digit = [](unsigned char c) { return c < 128 && std::isdigit(c) != 0; };
  const auto letter = [](unsigned char c) { return c < 128 && std::isalpha(c) != 0; };
  std::string out;
  bool new_word = false;  // a separator since the last letter or digit kept
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    const auto prev = i > 0 ? static_cast<unsigned char>(text[i - 1]) : 0;
    const auto next = i + 1 < text.size() ? static_cast<unsigned char>(text[i + 1]) : 0;
    if (ascii_alnum(c)) {
      // A word after a separator starts with a capital (camelCase, as BIDS's own
      // examples write task labels): "treadmill walk" -> "treadmillWalk".
      const bool capital = new_word && !out.empty() && letter(c);
      out += static_cast<char>(capital ? std::toupper(c) : c);
      new_word = false;
    } else if ((c == '.' || c == ',') && digit(prev) && digit(next)) {
      out += 'p';  // a decimal point: "1.0" -> "1p0", never "10"
    } else if (c == '/' && letter(prev) && letter(next)) {
      out += 'p';  // "per" between units: "m/s" -> "mps", "km/h" -> "kmph"
    } else if (c == '%') {
      out += "pct";
    } else if (c == '+') {
      out += "plus";
    } else if (c >= 128) {
      continue;  // a byte of a non-ASCII letter: dropped, inside its word ("Größe" -> "Gre")
    } else {
      new_word = true;  // spaces, dashes, underscores, other symbols
    }
  }
  return out;
}

BidsExportResult export_bids(const BidsExportOptions& o) {
  if (o.sessions.empty()) throw Error("BIDS export: no sessions given");
  if (o.out_dir.empty()) throw Error("BIDS export: no output folder given");
  {
    std::error_code ec;
    const auto st = fs::status(o.out_dir, ec);
    if (fs::exists(st) && !fs::is_directory(st))
      throw Error("BIDS export " + o.out_dir + ": is a file, expected a folder");
    if (fs::is_directory(st) && !o.force && !fs::is_empty(o.out_dir, ec))
      throw Error("BIDS export " + o.out_dir +
                  ": the folder exists and is not empty; give a new or empty folder, or force "
                  "to replace the dataset's files in it");
  }
  std::vector<std::string> inputs;
  for (const auto& in : o.sessions) inputs.push_back(in.session_path);

  // 1. Read and check every session, derive its labels.
  std::vector<Planned> planned;
  for (std::size_t i = 0; i < o.sessions.size(); ++i) {
    const BidsSessionInput& in = o.sessions[i];
    Planned pl;
    pl.input = &in;
    pl.index = i;
    pl.data = in.data
                  ? in.data
                  : std::make_shared<const SessionData>(read_session_for_export(in.session_path));
    for (const BidsChannel& c : in.extra_channels)
      if (static_cast<std::int64_t>(c.values.size()) != pl.data->frame_count())
        throw Error("BIDS export: channel " + c.name + " of " + in.session_path + " has " +
                    std::to_string(c.values.size()) + " values for " +
                    std::to_string(pl.data->frame_count()) + " frames");
    const SessionMetadata& m = pl.data->metadata;
    const auto label = [&](const std::string& given, const std::string& from_metadata,
                           const char* what) {
      if (!given.empty()) {
        if (!is_label(given))
          throw Error("BIDS export: " + std::string(what) + " label \"" + given + "\" for " +
                      in.session_path + ": a BIDS label has only letters and digits");
        return given;
      }
      std::string l = bids_label(from_metadata);
      if (l.empty())
        throw Error(in.session_path + ": the session's " + what + " \"" + from_metadata +
                    "\" has no letters or digits for a BIDS label; give a " + what + " label");
      return l;
    };
    pl.subject = label(in.subject_label, m.subject, "subject");
    pl.task = label(in.task_label, m.task, "task");
    // TaskName is the free text the label is derived from (BIDS: the label is
    // TaskName without its non-alphanumeric characters), the label when given.
    pl.task_name = in.task_label.empty() ? m.task : in.task_label;
    if (!in.session_label.empty()) {
      if (!is_label(in.session_label))
        throw Error("BIDS export: session label \"" + in.session_label + "\" for " +
                    in.session_path + ": a BIDS label has only letters and digits");
      pl.session = in.session_label;
    }
    planned.push_back(std::move(pl));
  }

  // 2. Session labels: 1, 2, ... per subject in start time order (ISO-8601
  // UTC text sorts chronologically), skipping labels given explicitly.
  std::map<std::string, std::vector<Planned*>> by_subject;
  std::map<std::string, std::string> subject_by_lower;
  for (auto& pl : planned) {
    const auto [it, fresh] = subject_by_lower.emplace(lower(pl.subject), pl.subject);
    if (!fresh && it->second != pl.subject)
      throw Error("BIDS export: subjects \"" + it->second + "\" and \"" + pl.subject +
                  "\" differ only in case, which folders on macOS and Windows do not tell apart");
    by_subject[pl.subject].push_back(&pl);
  }
  for (auto& [subject, list] : by_subject) {
    std::stable_sort(list.begin(), list.end(), [](const Planned* a, const Planned* b) {
      return a->data->metadata.start_time_utc < b->data->metadata.start_time_utc;
    });
    std::set<std::string> taken;
    for (const Planned* pl : list)
      if (!pl->session.empty()) taken.insert(pl->session);
    int next = 1;
    for (Planned* pl : list) {
      if (!pl->session.empty()) continue;
      while (taken.count(std::to_string(next))) ++next;
      pl->session = std::to_string(next++);
      taken.insert(pl->session);
    }
  }
  {
    std::map<std::string, std::string> seen;  // lower-case stem -> session path
    for (const auto& pl : planned) {
      const std::string key = lower(pl.subject + "_" + pl.session + "_" + pl.task);
      const auto [it, fresh] = seen.emplace(key, pl.input->session_path);
      if (!fresh)
        throw Error("BIDS export: " + it->second + " and " + pl.input->session_path +
                    " would both be sub-" + pl.subject + " ses-" + pl.session + " task-" + pl.task +
                    "; give one of them another session label");
    }
  }

  // 3. Render every file.
  BidsExportResult result;
  result.out_dir = o.out_dir;
  std::vector<PlannedFile> files;
  ordered_json description;
  description["Name"] = o.dataset_name.empty() ? "metrack export" : o.dataset_name;
  description["BIDSVersion"] = kBidsVersion;
  description["DatasetType"] = "raw";
  description["GeneratedBy"] = ordered_json::array(
      {{{"Name", "metrack"},
        {"Version", metrack::io::version_string()},
        {"Description", "Motion-BIDS export of metrack sessions (metrack-session/1)"}}});
  if (!o.authors.empty()) description["Authors"] = o.authors;
  files.push_back({"dataset_description.json", json_text(description), FileKind::kJson});
  std::string readme = "# " + description["Name"].get<std::string>() +
                       "\n\nMagnetoelectric distance tracking (metrack) in Motion-BIDS: one "
                       "distance per actuator-sensor pair (MISC channels, metres) at the rig's "
                       "frame rate, and the optical reference distances where a session has "
                       "them (tracksys-optical).\n";
  files.push_back({"README", readme, FileKind::kAny});
  std::string participants = tsv_line({"participant_id"});
  for (const auto& [subject, list] : by_subject) participants += tsv_line({"sub-" + subject});
  files.push_back({"participants.tsv", participants, FileKind::kTsv});
  ordered_json pj;
  pj["participant_id"] = {
      {"Description", "the subject label, derived from the metrack sessions' subject metadata"}};
  files.push_back({"participants.json", json_text(pj), FileKind::kJson});
  result.sessions.resize(planned.size());
  for (const auto& pl : planned) {
    auto session = session_files(pl, pl.input->extra_events, result.warnings);
    if (pl.data->recovered || !pl.data->closed_cleanly)
      result.warnings.push_back(
          pl.input->session_path +
          ": the session was not closed cleanly; exported the frames it holds");
    BidsSessionFiles& r = result.sessions[pl.index];
    r.session_path = pl.input->session_path;
    r.subject = pl.subject;
    r.session = pl.session;
    r.task = pl.task;
    for (auto& f : session) {
      r.files.push_back(f.rel);
      files.push_back(std::move(f));
    }
  }
  planned.clear();  // the sessions' data is not needed any more

  // 4. Folders, then every OutputFile checked and written, then all renamed.
  CreatedFolders folders;
  folders.make(o.out_dir);
  std::vector<OutputFile> outputs;
  outputs.reserve(files.size());
  for (const auto& f : files) {
    const fs::path target = fs::path(o.out_dir) / f.rel;
    folders.make(target.parent_path());
    outputs.emplace_back(target.string(), inputs, o.force, f.kind, "BIDS export");
    write_text(outputs.back(), f.text);
  }
  for (auto& out : outputs) out.commit();
  folders.release();
  for (const auto& f : files) result.files.push_back(f.rel);
  return result;
}

BidsSessionInput bids_session_input(const std::string& session_path,
                                    std::vector<std::string>* warnings,
                                    const std::string& static_path) {
  BidsSessionInput in;
  in.session_path = session_path;
  GaitOptions g;
  g.session_path = session_path;
  g.static_path = static_path;
  auto data = std::make_shared<SessionData>(read_session_for_export(session_path));
  add_knee_poses(g, *data);
  in.data = data;
  // The stride events of a walking session; a session without gait
  // (standing, too short) simply has none. A static trial that does not fit
  // is the caller's mistake, not a session without gait: it throws.
  if (!static_path.empty()) {
    const GaitJobResult r = run_gait(g, *in.data);
    for (const auto& [t, label] : gait_stride_events(r))
      in.extra_events.push_back({t, 0.0, label});
    in.extra_channels = knee_angle_channels(r);
  } else {
    try {
      for (const auto& [t, label] : gait_stride_events(run_gait(g, *in.data)))
        in.extra_events.push_back({t, 0.0, label});
    } catch (const Error& e) {
      if (warnings) warnings->push_back(session_path + ": no stride events (" + e.what() + ")");
    }
  }
  for (const Annotation& a : read_annotations(session_path, in.data->created_utc))
    in.extra_events.push_back({a.onset_s, a.duration_s, "annotation: " + a.label});
  return in;
}

}  // namespace metrack::io
