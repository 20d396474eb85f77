#include "io/export/csv_export.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.h"
#include "core/pipeline.h"
#include "io/output_file.h"
#include "io/record/session_replay.h"
#include "io/session_h5/session_reader.h"

namespace metrack::io {

namespace {

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

// OutputFile's kTsv refuses audio, session and JSON names too, but with a
// message that asks for .tsv; a CSV export says what it wants.
void check_csv_name(const std::string& path) {
  static const std::array<const char*, 13> kOther = {".h5",   ".hdf5", ".json", ".wav",  ".wave",
                                                     ".w64",  ".rf64", ".caf",  ".flac", ".aif",
                                                     ".aiff", ".ogg",  ".tsv"};
  const std::string ext = lower_extension(path);
  if (std::find(kOther.begin(), kOther.end(), ext) != kOther.end())
    throw Error("CSV export " + path + ": a " + ext + " name for a CSV table; name it .csv");
}

std::string time_text(double t_s) {
  return format_number(t_s) + " s";
}

}  // namespace

std::string csv_field(const std::string& text) {
  const bool quote = text.find_first_of(",\"\r\n") != std::string::npos ||
                     (!text.empty() && (text.front() == ' ' || text.back() == ' '));
  if (!quote) return text;
  std::string out = "\"";
  for (const char c : text) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + '"';
}

std::string csv_table_text(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows) {
  if (header.empty()) throw Error("CSV table: no columns");
  const auto line = [](const std::vector<std::string>& fields) {
    std::string out;
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (i) out += ',';
      out += csv_field(fields[i]);
    }
    return out + '\n';
  };
  std::string text = line(header);
  for (std::size_t r = 0; r < rows.size(); ++r) {
    if (rows[r].size() != header.size())
      throw Error("CSV table: row " + std::to_string(r + 1) + " has " +
                  std::to_string(rows[r].size()) + " fields, the header " +
                  std::to_string(header.size()));
    text += line(rows[r]);
  }
  return text;
}

void write_csv_table(const std::string& path, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows,
                     const CsvWriteOptions& options) {
  check_csv_name(path);
  // The text first: a malformed table throws before any file is reserved.
  const std::string text = csv_table_text(header, rows);
  write_text_output(path, text, options.inputs, options.force, FileKind::kTsv, "CSV table");
}

std::string reason_text(std::uint8_t code) {
  // The session's "codes" attribute is written from these same names
  // (session_writer.cpp, reason_codes()), so they are the file's own text.
  const std::string name = to_string(static_cast<InvalidReason>(code));
  return name == "?" ? "code " + std::to_string(code) : name;
}

bool has_reference(const SessionData& s) {
  for (const auto& pair : s.reference_distance_m)
    for (const double r : pair)
      if (!std::isnan(r)) return true;
  return false;
}

SessionData read_session_for_export(const std::string& path) {
  const SessionReader reader(path);  // throws naming the file: missing, foreign, damaged
  (void)session_rig(reader);         // the one session check (session_replay.h)
  SessionData s = reader.read_frame_results();
  const auto bad = [&](std::int64_t frame, const std::string& what) -> Error {
    return Error(path + ": frame " + std::to_string(frame) + ": " + what +
                 " (a damaged session; it is not exported)");
  };
  const std::int64_t frames = s.frame_count();
  if (frames == 0) throw Error(path + ": the session has no frames, nothing to export");
  const std::size_t pairs = s.layout.pair_names.size();
  if (s.distance_m.size() != pairs || s.reason.size() != pairs ||
      s.reference_distance_m.size() != pairs)
    throw Error(path + ": the per-pair datasets do not match pair_names (a damaged session)");
  for (std::size_t p = 0; p < pairs; ++p)
    if (static_cast<std::int64_t>(s.distance_m[p].size()) != frames ||
        static_cast<std::int64_t>(s.reason[p].size()) != frames ||
        static_cast<std::int64_t>(s.reference_distance_m[p].size()) != frames)
      throw Error(path + ": pair " + s.layout.pair_names[p] +
                  " has fewer rows than time_s (a damaged session)");
  for (std::int64_t f = 0; f < frames; ++f) {
    const double t = s.time_s[f];
    if (!std::isfinite(t)) throw bad(f, "time_s is " + format_number(t));
    if (f > 0 && !(t > s.time_s[f - 1]))
      throw bad(f, "time_s " + format_number(t) + " does not increase");
    for (std::size_t p = 0; p < pairs; ++p) {
      const double d = s.distance_m[p][f], r = s.reference_distance_m[p][f];
      if (s.reason[p][f] == 0 && !(std::isfinite(d) && d >= 0.0))
        throw bad(f, "pair " + s.layout.pair_names[p] + " is marked valid with distance_m " +
                         format_number(d));
      if (!std::isnan(r) && !(std::isfinite(r) && r >= 0.0))
        throw bad(
            f, "pair " + s.layout.pair_names[p] + " has reference_distance_m " + format_number(r));
    }
  }
  // A session that was not closed cleanly is still a recording: exported, and
  // the exporters warn about it.
  return s;
}

CsvExportResult export_csv(const CsvExportOptions& o) {
  if (o.session_path.empty()) throw Error("CSV export: no session given");
  if (o.out_path.empty()) throw Error("CSV export: no output file given");
  check_csv_name(o.out_path);
  const double from_s = std::isnan(o.from_s) ? -INFINITY : o.from_s;
  const double to_s = std::isnan(o.to_s) ? INFINITY : o.to_s;
  if (from_s > to_s)
    throw Error("CSV export: the time range " + time_text(from_s) + " to " + time_text(to_s) +
                " is empty (from > to)");
  // The output's checks before the (long) read: a refused name costs nothing.
  check_output_path(o.out_path, {o.session_path}, o.force, FileKind::kTsv, "CSV export");

  const SessionData s = read_session_for_export(o.session_path);
  const auto& names = s.layout.pair_names;

  CsvExportResult result;
  result.path = o.out_path;
  std::vector<std::size_t> columns;
  if (o.pairs.empty()) {
    for (std::size_t p = 0; p < names.size(); ++p) columns.push_back(p);
  } else {
    for (const auto& want : o.pairs) {
      const auto it = std::find(names.begin(), names.end(), want);
      if (it == names.end()) {
        std::string all;
        for (const auto& n : names) all += (all.empty() ? "" : ", ") + n;
        throw Error(o.session_path + ": no pair " + want + " (the session has " + all + ")");
      }
      const std::size_t p = static_cast<std::size_t>(it - names.begin());
      if (std::find(columns.begin(), columns.end(), p) != columns.end())
        throw Error("CSV export: pair " + want + " is selected twice");
      columns.push_back(p);
    }
  }
  for (const std::size_t p : columns) result.pairs.push_back(names[p]);
  // Reference columns for every pair or none: one layout per session, so a
  // script reads every export of it the same way.
  result.reference = has_reference(s);

  const std::int64_t frames = s.frame_count();
  std::int64_t first = 0;
  while (first < frames && s.time_s[first] < from_s) ++first;
  std::int64_t last = first;  // one past
  while (last < frames && s.time_s[last] <= to_s) ++last;
  if (last == first)
    throw Error(o.session_path + ": no frame between " + time_text(from_s) + " and " +
                time_text(to_s) + " (the session covers " + time_text(s.time_s.front()) + " to " +
                time_text(s.time_s.back()) + ")");
  if (s.recovered || !s.closed_cleanly)
    result.warnings.push_back(o.session_path +
                              ": the session was not closed cleanly; exported the frames it holds");

  OutputFile out(o.out_path, {o.session_path}, o.force, FileKind::kTsv, "CSV export");
  {
    std::ofstream f(out.temp_path(), std::ios::binary);
    if (!f) throw Error(o.out_path + ": cannot write the CSV export");
    std::vector<std::string> header = {"time_s"};
    for (const std::size_t p : columns) {
      const std::string& n = names[p];
      header.push_back(n + "_distance_m");
      if (result.reference) {
        header.push_back(n + "_reference_m");
        header.push_back(n + "_error_m");
      }
      header.push_back(n + "_valid");
      header.push_back(n + "_reason");
    }
    f << csv_table_text(header, {});
    std::string line;
    for (std::int64_t k = first; k < last; ++k) {
      line = format_number(s.time_s[k]);
      for (const std::size_t p : columns) {
        const bool valid = s.reason[p][k] == 0;
        // An invalid estimate is n/a whatever number the file holds there.
        const double d = valid ? s.distance_m[p][k] : NAN;
        line += ',';
        line += format_number(d);
        if (result.reference) {
          const double r = s.reference_distance_m[p][k];
          line += ',';
          line += format_number(r);
          line += ',';
          line += format_number(d - r);  // NaN (n/a) when either is missing
        }
        line += valid ? ",1," : ",0,";
        line += csv_field(reason_text(s.reason[p][k]));
      }
      line += '\n';
      f << line;
    }
    f.close();
    if (!f) throw Error(o.out_path + ": write failed (disk full?)");
  }
  out.commit();
  result.rows = last - first;
  return result;
}

}  // namespace metrack::io
