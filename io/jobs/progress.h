#pragma once
// Long jobs report progress through a callback that may cancel them: it gets
// the fraction done (0..1) and returns false to stop. Jobs call it at most a
// few times a second of their own work, never per sample.
#include <functional>

namespace metrack::io {

using Progress = std::function<bool(double fraction)>;

inline bool keep_going(const Progress& p, double fraction) { return !p || p(fraction); }

}  // namespace metrack::io
