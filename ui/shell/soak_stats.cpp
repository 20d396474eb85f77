#include "ui/shell/soak_stats.h"

#include <sys/resource.h>

#include <cstdio>
#include <fstream>
#include <string>

#include <QAbstractEventDispatcher>
#include <QApplication>
#include <QFile>
#include <QTextStream>
#include <QWidget>

namespace metrack::ui {

namespace {

long rss_kb() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 12, '\n');
  }
  return -1;
}

double cpu_s() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

void count(QObject* root, ObjectCensus& c) {
  ++c.objects;
  // Every running timer, QTimer or QObject::startTimer, is registered with
  // the thread's event dispatcher for its object.
  if (auto* d = QAbstractEventDispatcher::instance(root->thread()))
    c.active_timers += static_cast<int>(d->registeredTimers(root).size());
  for (QObject* child : root->children()) count(child, c);
}

}  // namespace

ObjectCensus census_objects() {
  ObjectCensus c;
  if (qApp) count(qApp, c);
  for (QWidget* w : QApplication::topLevelWidgets())
    if (!w->parent()) count(w, c);
  return c;
}

SoakStats::SoakStats(const QString& path, int interval_ms, QObject* parent)
    : QObject(parent), path_(path) {
  QFile f(path_);
  if (f.exists() || !f.open(QIODevice::WriteOnly | QIODevice::NewOnly | QIODevice::Text)) {
    std::fprintf(stderr, "metrack-studio: --stats %s: %s\n", qPrintable(path_),
                 f.exists() ? "file exists (choose a new name)" : qPrintable(f.errorString()));
    return;
  }
  QTextStream(&f) << "elapsed_s\trss_kb\tcpu_s\tqobjects\tactive_timers\n";
  ok_ = true;
  clock_.start();
  timer_.setInterval(interval_ms);
  connect(&timer_, &QTimer::timeout, this, &SoakStats::sample);
  timer_.start();
}

void SoakStats::sample() {
  if (!ok_) return;
  QFile f(path_);
  if (!f.open(QIODevice::Append | QIODevice::Text)) return;
  const ObjectCensus c = census_objects();
  QTextStream(&f) << QString::number(static_cast<double>(clock_.elapsed()) / 1000.0, 'f', 1) << '\t'
                  << rss_kb() << '\t' << QString::number(cpu_s(), 'f', 2) << '\t' << c.objects
                  << '\t' << c.active_timers << '\n';
}

}  // namespace metrack::ui
