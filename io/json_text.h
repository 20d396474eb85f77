#pragma once
// parse_json_text: the one way metrack parses a JSON text a user can have
// touched (files, and the JSON stored in sessions, characterization sessions
// and calibration sets). Header-only so that io/session_h5, a library of its
// own without the rest of io, parses through it too.
#include <algorithm>
#include <string>

#include <nlohmann/json.hpp>

#include "core/error.h"

namespace metrack::io {

// The deepest nesting of arrays and objects any JSON document metrack reads
// may have. metrack's own documents nest 6 levels (rig.json: sensors[].
// elements[].carrier_phase_deg[]); the parser recurses once per level, so a
// document nested 100,000 levels deep would overflow the stack.
inline constexpr int kMaxJsonDepth = 256;

// nlohmann's exception text as a user reads it: "[json.exception.parse_error.101]
// parse error at line 3, column 5: ..." without its tag; other text as it is.
inline std::string json_library_words(const std::string& what) {
  if (what.rfind("[json.exception.", 0) == 0) {
    const auto close = what.find("] ");
    if (close != std::string::npos) return what.substr(close + 2);
  }
  return what;
}

namespace json_text_detail {

// 1-based line of byte offset `pos` in text.
inline std::size_t line_of(const std::string& text, std::size_t pos) {
  pos = std::min(pos, text.size());
  return 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + pos, '\n'));
}


// Refuses nesting deeper than kMaxJsonDepth before the (recursive) parser
// sees the text. Brackets inside strings do not count; a malformed text is
// left to the parser to describe.
inline void check_depth(const std::string& text, const std::string& origin) {
  int depth = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\')
        ++i;  // the escaped character cannot end the string
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth)
        throw Error(origin + ": nested deeper than " + std::to_string(kMaxJsonDepth) +
                    " levels (at line " + std::to_string(line_of(text, i)) +
                    "): not a document metrack reads");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace json_text_detail

// Parses text; a syntax error, a number JSON cannot hold (1e400) or nesting
// deeper than kMaxJsonDepth names the origin and the line.
inline nlohmann::json parse_json_text(const std::string& text, const std::string& origin) {
  using namespace json_text_detail;
  check_depth(text, origin);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    if (text.find_first_not_of(" \t\r\n") == std::string::npos)
      throw Error(origin + ": empty file, expected a JSON document");
    throw Error(origin + ": not valid JSON (" + json_library_words(e.what()) + ")");
  } catch (const nlohmann::json::exception& e) {
    // out_of_range.406 "number overflow parsing '1e400'" has no position:
    // find the number in the text.
    std::string msg = json_library_words(e.what());
    const auto q1 = msg.find('\''), q2 = msg.rfind('\'');
    if (q1 != std::string::npos && q2 > q1 + 1) {
      const auto at = text.find(msg.substr(q1 + 1, q2 - q1 - 1));
      if (at != std::string::npos) msg += " at line " + std::to_string(line_of(text, at));
    }
    throw Error(origin + ": not valid JSON (" + msg + ")");
  }
}

}  // namespace metrack::io
