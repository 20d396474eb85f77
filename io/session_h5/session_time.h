#pragma once
// UTC wall-clock time stamps for the session file (ISO-8601, millisecond
// resolution, "Z" suffix), e.g. "2024-05-01T12:34:56.789Z".
#include <string>

namespace metrack::io::session {

std::string utc_now_iso8601();

}  // namespace metrack::io::session
