#pragma once
// A byte count as the Live workspace shows it ("12.3 MB"): its status bar and
// the summary of a closed recording.
#include <QString>

namespace metrack::ui {

inline QString format_bytes(double b) {
  if (b >= 1e9) return QString("%1 GB").arg(b / 1e9, 0, 'f', 1);
  if (b >= 1e6) return QString("%1 MB").arg(b / 1e6, 0, 'f', 1);
  return QString("%1 kB").arg(b / 1e3, 0, 'f', 0);
}

}  // namespace metrack::ui
