#pragma once
// Normative band files (docs/user/formats/normative-bands.md): the JSON that
// holds a band's published values with their citations, the bands built into
// metrack (resources/normative/*.json, compiled in), and a user's own file.
//
//   {"format": "metrack-normative-band/1", "name": "...", "title": "...",
//    "parameters": [{"parameter": "stride time", "unit": "s", "mean": 1.10, "sd": 0.07,
//                    "source": {"citation": ..., "population": ..., "speed": ...,
//                               "data_file": ..., "derivation": ...},
//                    "mdc": {"value": ..., "source": {...}}}],           (optional)
//    "curves": [{"curve": "knee flexion", "unit": "deg", "percent": [0, 2, ..., 100],
//                "mean": [...], "sd": [...], "source": {...}}]}
//   or {"format": ..., "name": ..., "title": ..., "include": ["other-band", ...]}
//
// Refused, with one message naming the file and the key: another format, a
// parameter the gait report does not have (or in another unit), a value
// outside its plausible range (core/plausible_range.h), a negative SD, a
// curve that is not ascending from 0 to 100 %, a source without a citation,
// population, speed or data_file, an include that is no built-in band or
// includes again.
#include <optional>
#include <string>
#include <vector>

#include "core/gait/normative_band.h"

namespace metrack::io {

// A minimal detectable change of a parameter between two visits, with the
// study it comes from.
struct ParameterMdc {
  std::string parameter, unit;
  double value = 0.0;
  gait::BandSource source;
};

struct BandFile {
  gait::NormativeBand band;  // curves resampled to gait::kCurvePoints points
  std::vector<ParameterMdc> mdc;
};

// Parses a band file's text; `origin` names it in messages.
BandFile parse_band_file(const std::string& text, const std::string& origin);

// The built-in bands' names, sorted ("default" among them).
std::vector<std::string> builtin_band_names();

// `name_or_path`: a built-in band's name, or a path to a band file (a name
// ending in .json). Throws metrack::Error naming it and listing the built-in
// names when it is neither.
BandFile load_band(const std::string& name_or_path);

// The band used when none is chosen.
inline constexpr char kDefaultBand[] = "default";

// The MDC of a parameter in `file`, or nullptr.
const ParameterMdc* find_mdc(const BandFile& file, const std::string& parameter,
                             const std::string& unit);

}  // namespace metrack::io
