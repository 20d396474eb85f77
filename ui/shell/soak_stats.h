#pragma once
// `metrack-studio --stats FILE`: once a minute the studio appends what a
// long-running GUI must keep flat (packaging/soak-studio.sh checks it): its
// resident memory, the CPU time it used, and how many QObjects and active
// timers exist under the application and its windows.
#include <QElapsedTimer>
#include <QObject>
#include <QString>
#include <QTimer>

namespace metrack::ui {

struct ObjectCensus {
  int objects = 0;        // every QObject under the app and its top-level widgets
  int active_timers = 0;  // timers registered for them (QTimer or startTimer)
};
ObjectCensus census_objects();

class SoakStats : public QObject {
 public:
  // Writes the header line at once (refuses an existing file: prints why and
  // writes nothing), then a line every interval_ms.
  SoakStats(const QString& path, int interval_ms, QObject* parent = nullptr);
  bool ok() const { return ok_; }
  void sample();  // one line now

 private:
  QString path_;
  QTimer timer_;
  QElapsedTimer clock_;
  bool ok_ = false;
};

}  // namespace metrack::ui
