#pragma once
// Text helpers the report's pages and its PDF file share (ui/report only).
#include <string>

#include <QString>

namespace metrack::ui::report_text {

inline QString qs(const std::string& s) {
  return QString::fromStdString(s);
}
inline QString or_na(const std::string& s) {
  return s.empty() ? QStringLiteral("n/a") : qs(s);
}
// "2026-12-16T09:40:14.490656Z" -> "2026-12-16 09:40:14 UTC"; anything else as it is.
inline QString readable_utc(const std::string& iso) {
  if (iso.empty()) return QStringLiteral("n/a");
  if (iso.size() >= 19 && iso[10] == 'T') {
    QString s = qs(iso.substr(0, 10) + " " + iso.substr(11, 8));
    if (iso.back() == 'Z') s += " UTC";
    return s;
  }
  return qs(iso);
}

}  // namespace metrack::ui::report_text
