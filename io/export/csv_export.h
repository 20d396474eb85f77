#pragma once
// Exports of a session for other tools (docs/user/formats/exports.md): one CSV of
// a session's distances, and the generic CSV writer a second table (the gait
// parameters) goes through. Every file goes through io/output_file.h: never
// over an input, an existing file only when forced, complete or not at all.
//
// Numbers are written locale-independently (std::to_chars, '.' as the decimal
// point whatever the user's locale) in their shortest form that reads back to
// the same double, so a round trip through the CSV is exact; a missing value
// is "n/a", as in every metrack table (docs/user/formats/formats.md).
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "io/number_text.h"
#include "io/session_h5/session_types.h"

namespace metrack::io {

struct CsvExportOptions {
  std::string session_path;
  std::string out_path;  // .csv; never the session, an existing file only with force
  bool force = false;
  std::vector<std::string> pairs;  // in this column order; empty = every pair in rig order
  // Frames with from_s <= time_s <= to_s (seconds after the first sample, the
  // session's time base). NaN or an infinity = open on that side.
  double from_s = -std::numeric_limits<double>::infinity();
  double to_s = std::numeric_limits<double>::infinity();
};

struct CsvExportResult {
  std::string path;
  std::vector<std::string> pairs;     // the pairs written, in column order
  std::int64_t rows = 0;              // frames written
  bool reference = false;             // reference_m and error_m columns were written
  std::vector<std::string> warnings;  // e.g. a session that was not closed cleanly
};

// Reads the session, writes the CSV (layout: docs/user/formats/exports.md). Throws
// metrack::Error naming the file for a damaged or foreign session, a pair the
// session does not have, an empty time range, or an output the rules refuse.
CsvExportResult export_csv(const CsvExportOptions& options);

// ---------------------------------------------------------------- helpers ---

// format_number (io/number_text.h): the shortest text that reads back.

// One CSV field as RFC 4180 wants it: quoted (with "" for a quote) when it
// holds a comma, a quote, a line break or leading/trailing spaces.
std::string csv_field(const std::string& text);

// The CSV text of a table: one header row, then the rows, '\n' line ends.
// Every row must have as many fields as the header (throws otherwise).
std::string csv_table_text(const std::vector<std::string>& header,
                           const std::vector<std::vector<std::string>>& rows);

struct CsvWriteOptions {
  std::vector<std::string> inputs;  // files of the run the output must not replace
  bool force = false;               // replace an existing file
};

// Writes csv_table_text(header, rows) to `path` through an OutputFile (a
// temporary name, then a rename): the generic writer of every metrack CSV.
void write_csv_table(const std::string& path, const std::vector<std::string>& header,
                     const std::vector<std::vector<std::string>>& rows,
                     const CsvWriteOptions& options = {});

// A session read for an export (its per-frame results, events and metadata;
// the field matrices, coil currents and poses stay empty), with the checks
// every exporter needs: times
// finite and increasing, a valid estimate finite and non-negative, a
// reference distance NaN or finite and non-negative. Throws metrack::Error
// naming the file, the frame and the pair otherwise.
SessionData read_session_for_export(const std::string& path);

// The name of a reason code, as the session's /frames/reason "codes"
// attribute spells it ("valid", "window filling", ...); "code N" for a code
// this metrack does not know (a newer writer).
std::string reason_text(std::uint8_t code);

// Whether any pair of the session has a reference distance anywhere.
bool has_reference(const SessionData& session);

}  // namespace metrack::io
