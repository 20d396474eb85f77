#include "io/review/sidecar_envelope.h"

#include "core/error.h"

namespace metrack::io {

SidecarSession read_sidecar_envelope(const nlohmann::json& doc, const JsonReader& r,
                                     const std::string& format) {
  if (!doc.is_object()) r.fail("", "expected an object");
  const std::string found = r.text(doc, "", "format");
  if (found != format)
    r.fail("format", "\"" + found + "\" is not " + format + " (a newer metrack?)");
  const nlohmann::json& session = r.object(doc, "", "session");
  return {r.text(session, "session", "file"), r.text(session, "session", "created_utc")};
}

void check_sidecar_belongs(const SidecarSession& s, const std::string& sidecar_path,
                           const std::string& session_path, const std::string& created_utc,
                           const std::string& what, const std::string& action) {
  if (s.created_utc != created_utc)
    throw Error(sidecar_path + ": the " + what + " of another recording (" + s.file +
                ", created " + s.created_utc + "), not of " + session_path + " (created " +
                created_utc + "); move it away to " + action);
}

nlohmann::ordered_json sidecar_envelope_json(const std::string& format, const SidecarSession& s) {
  nlohmann::ordered_json doc;
  doc["format"] = format;
  doc["session"] = {{"file", s.file}, {"created_utc", s.created_utc}};
  return doc;
}

}  // namespace metrack::io
