#pragma once
// The envelope every review sidecar shares (the annotations, the stride event edits;
// docs/user/formats/annotations.md): {"format": F, "session": {"file", "created_utc"}, ...}.
// The session's creation time ties a sidecar to its recording: a copy of another recording's
// sidecar under this session's name is refused, never merged into.
#include <string>

#include <nlohmann/json.hpp>

#include "io/json_reader.h"

namespace metrack::io {

struct SidecarSession {
  std::string file, created_utc;  // the session's file name and its /metadata created_utc
};

// The document's format (must be `format`) and session; throws metrack::Error through `r`
// naming the key otherwise.
SidecarSession read_sidecar_envelope(const nlohmann::json& doc, const JsonReader& r,
                                     const std::string& format);

// Throws metrack::Error unless `s` is of the recording created at `created_utc`:
// "SIDECAR: the WHAT of another recording (...), not of SESSION (...); move it away to ACTION".
void check_sidecar_belongs(const SidecarSession& s, const std::string& sidecar_path,
                           const std::string& session_path, const std::string& created_utc,
                           const std::string& what, const std::string& action);

// {"format": format, "session": {...}}, to which the caller adds its list.
nlohmann::ordered_json sidecar_envelope_json(const std::string& format, const SidecarSession& s);

}  // namespace metrack::io
