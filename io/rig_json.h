#pragma once
// rig.json (docs/user/formats/formats.md, "format": "metrack-rig/1") <-> core::Rig, with
// nlohmann-json. Unknown keys are kept (through Rig::source_json) and ignored;
// a missing required key or an impossible value is a metrack::Error that names
// the file and the key path, e.g.
//   "rig.json: sensors[1].elements[2].input_channel: missing".
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/rig.h"

namespace metrack::io {

inline constexpr const char* kRigFormat = "metrack-rig/1";

// origin names the document in messages (usually the file name).
Rig rig_from_json(const nlohmann::json& doc, const std::string& origin);
nlohmann::json rig_to_json(const Rig& rig);

// Reads and validates; warnings (validate_rig) are returned through `warnings`.
Rig read_rig_file(const std::string& path, std::vector<std::string>* warnings = nullptr);
// The same from rig.json text (e.g. a session's /rig_json); origin names it.
Rig parse_rig(const std::string& text, const std::string& origin,
              std::vector<std::string>* warnings = nullptr);
// The rig.json text of a rig (2-space indent, trailing newline).
std::string rig_text(const Rig& rig);
// Through io/output_file.h: refuses an input of the run and, unless forced, an
// existing file; temporary name, then rename.
void write_rig_file(const std::string& path, const Rig& rig,
                    const std::vector<std::string>& inputs = {}, bool force = false);

}  // namespace metrack::io
