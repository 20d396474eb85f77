#include "ui/review/review_workspace.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

#include <QCloseEvent>
#include <QComboBox>
#include <QDir>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
#include <QEventLoop>
#include <QFileDialog>
#include <QFileInfo>
#include <QFormLayout>
#include <QGridLayout>
#include <QGroupBox>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QInputDialog>
#include <QLabel>
#include <QListWidget>
#include <QMenu>
#include <QMenuBar>
#include <QMimeData>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QScrollArea>
#include <QSettings>
#include <QSplitter>
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QUrl>
#include <QVBoxLayout>

#include "io/export/bids_export.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "io/review/session_overview.h"
#include "ui/plots/plot_widget.h"
#include "ui/report/report_preview_dialog.h"
#include "ui/report/report_renderer.h"

namespace metrack::ui {

namespace {

constexpr int kOverviewColumns = 1000;
constexpr std::size_t kMaxPointsPerCurve = 4000;
constexpr int kRecentCount = 8;
constexpr std::uint8_t kReasonCodes = 6;  // 0 valid, 1..5 (core/pipeline.h InvalidReason)

const QColor kDistanceColor(0x1f, 0x77, 0xb4);
const QColor kReferenceColor(0xd6, 0x27, 0x28);

// Min and max per bucket, in the order they occur, so that a long range keeps
// its extremes in at most kMaxPointsPerCurve points (drawing only: no DSP).
void decimate(const std::vector<double>& t, const std::vector<double>& y, std::size_t first,
              std::size_t last, std::vector<double>& xo, std::vector<double>& yo) {
  xo.clear();
  yo.clear();
  const std::size_t n = last - first;
  if (n <= kMaxPointsPerCurve) {
    xo.assign(t.begin() + static_cast<std::ptrdiff_t>(first),
              t.begin() + static_cast<std::ptrdiff_t>(last));
    yo.assign(y.begin() + static_cast<std::ptrdiff_t>(first),
              y.begin() + static_cast<std::ptrdiff_t>(last));
    return;
  }
  const std::size_t buckets = kMaxPointsPerCurve / 2;
  for (std::size_t b = 0; b < buckets; ++b) {
    const std::size_t lo = first + n * b / buckets, hi = first + n * (b + 1) / buckets;
    std::size_t imin = lo, imax = lo;
    bool any = false;
    for (std::size_t i = lo; i < hi; ++i) {
      if (!std::isfinite(y[i])) continue;
      if (!any || y[i] < y[imin]) imin = i;
      if (!any || y[i] > y[imax]) imax = i;
      any = true;
    }
    if (!any) {
      xo.push_back(t[lo]);
      yo.push_back(std::numeric_limits<double>::quiet_NaN());
      continue;
    }
    const std::size_t a = std::min(imin, imax), c = std::max(imin, imax);
    xo.push_back(t[a]);
    yo.push_back(y[a]);
    if (c != a) {
      xo.push_back(t[c]);
      yo.push_back(y[c]);
    }
  }
}

QString cm(double m) {
  return std::isfinite(m) ? QString::number(m * 100.0, 'f', 2) : "n/a";
}

QString duration_text(double s) {
  if (!std::isfinite(s)) return "n/a";
  const int total = static_cast<int>(s);
  return QString("%1 s (%2:%3)")
      .arg(s, 0, 'f', 2)
      .arg(total / 60)
      .arg(total % 60, 2, 10, QChar('0'));
}

}  // namespace

ReviewWorkspace::ReviewWorkspace(QWidget* parent) : QMainWindow(parent) {
  setObjectName("reviewWorkspace");
  setWindowTitle("Review");
  setAcceptDrops(true);
  buildUi();
  QSettings settings;
  restoreState(settings.value("review/state").toByteArray());
  refreshRecentMenu();
  message("Open a session (File ▸ Open session…, or drop a .h5 here).");
}

ReviewWorkspace::~ReviewWorkspace() = default;

void ReviewWorkspace::buildUi() {
  // Menus.
  QMenu* file = new QMenu("&File", this);
  QAction* open = file->addAction("&Open session…");
  open->setShortcut(QKeySequence::Open);
  connect(open, &QAction::triggered, this, [this] {
    const QString p = QFileDialog::getOpenFileName(this, "Open session", {},
                                                   "metrack sessions (*.h5);;All files (*)");
    if (!p.isEmpty()) openSession(p);
  });
  recent_menu_ = file->addMenu("Open &recent");
  file->addSeparator();
  QAction* csv = file->addAction("Export the range as &CSV…");
  QAction* bids = file->addAction("Export the session as &BIDS…");
  QAction* report = file->addAction("Clinician &report of the range…");
  QMenu* review = new QMenu("&Review", this);
  QAction* play = review->addAction("&Play from the range's start");
  play->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_P));
  QAction* annotate = review->addAction("&Annotate the range…");
  annotate->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_M));
  menus_ = {file, review};
  menuBar()->addMenu(file);
  menuBar()->addMenu(review);

  // Metadata and events (a dock).
  auto* meta_widget = new QWidget;
  auto* meta_layout = new QVBoxLayout(meta_widget);
  auto* meta_box = new QGroupBox("Session");
  meta_form_ = new QFormLayout(meta_box);
  for (const char* field : {"File", "Subject", "Task", "Operator", "Notes", "Start", "Duration",
                            "Frames", "Pairs", "Calibration", "Quality", "End", "Closed"}) {
    const QString f = QString::fromLatin1(field);
    auto* l = new QLabel("—");
    l->setWordWrap(true);
    l->setTextInteractionFlags(Qt::TextSelectableByMouse);
    l->setObjectName("meta" + f);
    meta_form_->addRow(f + ":", l);
    meta_.emplace_back(f, l);
  }
  meta_layout->addWidget(meta_box);
  meta_layout->addWidget(new QLabel("Events (click: the 10 s around it):"));
  events_ = new QListWidget;
  events_->setObjectName("events");
  meta_layout->addWidget(events_, 1);
  connect(events_, &QListWidget::itemClicked, this, [this](QListWidgetItem* item) {
    const double t = item->data(Qt::UserRole).toDouble();
    setRange(t - 5.0, t + 5.0);
  });
  auto* dock = new QDockWidget("Session", this);
  dock->setObjectName("reviewSessionDock");
  dock->setWidget(meta_widget);
  addDockWidget(Qt::LeftDockWidgetArea, dock);

  // Centre: overview strip + range, then tabs (grid, statistics, gait).
  auto* central = new QWidget;
  auto* v = new QVBoxLayout(central);
  auto* top = new QHBoxLayout;
  top->addWidget(new QLabel("Overview of pair:"));
  pair_combo_ = new QComboBox;
  pair_combo_->setObjectName("overviewPair");
  top->addWidget(pair_combo_);
  top->addSpacing(16);
  top->addWidget(new QLabel("Range from"));
  from_box_ = new QDoubleSpinBox;
  from_box_->setObjectName("rangeFrom");
  to_box_ = new QDoubleSpinBox;
  to_box_->setObjectName("rangeTo");
  for (QDoubleSpinBox* b : {from_box_, to_box_}) {
    b->setDecimals(2);
    b->setSuffix(" s");
    b->setRange(0.0, 1e7);
    b->setKeyboardTracking(false);
  }
  top->addWidget(from_box_);
  top->addWidget(new QLabel("to"));
  top->addWidget(to_box_);
  top->addStretch(1);
  v->addLayout(top);
  // What to do with the range: look at it live, note something, hand it on.
  auto* actions = new QHBoxLayout;
  play_button_ = new QPushButton("▶ Play from here");
  play_button_->setObjectName("playButton");
  play_button_->setToolTip(
      "Replay the session from the range's start in the Live workspace (spectra, coils, "
      "health of that moment)");
  annotate_button_ = new QPushButton("Annotate…");
  annotate_button_->setObjectName("annotateButton");
  annotate_button_->setToolTip(
      "A note on the range, kept beside the session (SESSION.h5.annotations.json); the "
      "session itself is never written");
  gait_button_ = new QPushButton("Gait parameters");
  gait_button_->setToolTip("Stride times, cadence, ranges and symmetry of the range");
  csv_button_ = new QPushButton("Export CSV…");
  csv_button_->setToolTip("The range's distances (and reference, error) as CSV");
  bids_button_ = new QPushButton("Export BIDS…");
  bids_button_->setToolTip("The whole session as a Motion-BIDS dataset");
  report_button_ = new QPushButton("Clinician report…");
  report_button_->setObjectName("reportButton");
  report_button_->setToolTip("A one- or two-page PDF of the range, previewed before saving");
  for (QPushButton* b : {play_button_, annotate_button_}) actions->addWidget(b);
  actions->addStretch(1);
  for (QPushButton* b : {gait_button_, csv_button_, bids_button_, report_button_})
    actions->addWidget(b);
  v->addLayout(actions);

  overview_plot_ = new PlotWidget;
  overview_plot_->setObjectName("overviewPlot");
  overview_plot_->setMinimumHeight(110);
  overview_plot_->setMaximumHeight(160);
  overview_plot_->setYLabel("m");
  overview_plot_->setYAuto(true, 0.02);
  overview_min_ = overview_plot_->addStaticCurve(kDistanceColor, "min");
  overview_max_ = overview_plot_->addStaticCurve(kDistanceColor.darker(140), "max");
  v->addWidget(overview_plot_);

  auto* tabs = new QTabWidget;
  tabs_ = tabs;
  grid_host_ = new QWidget;
  grid_ = new QGridLayout(grid_host_);
  tabs->addTab(grid_host_, "Distances");
  stats_table_ = new QTableWidget;
  stats_table_->setObjectName("statisticsTable");
  stats_table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  stats_table_->verticalHeader()->setVisible(false);
  tabs->addTab(stats_table_, "Statistics");
  gait_text_ = new QPlainTextEdit;
  gait_text_->setObjectName("gaitText");
  gait_text_->setReadOnly(true);
  gait_text_->setLineWrapMode(QPlainTextEdit::NoWrap);
  QFont mono("monospace");
  mono.setStyleHint(QFont::Monospace);
  gait_text_->setFont(mono);
  tabs->addTab(gait_text_, "Gait");
  v->addWidget(tabs, 1);
  setCentralWidget(central);

  status_ = new QLabel;
  statusBar()->addWidget(status_, 1);
  job_progress_ = new QProgressBar;
  job_progress_->setRange(0, 1000);
  job_progress_->setMaximumWidth(180);
  job_progress_->setVisible(false);
  cancel_button_ = new QPushButton("Cancel");
  cancel_button_->setVisible(false);
  statusBar()->addPermanentWidget(job_progress_);
  statusBar()->addPermanentWidget(cancel_button_);
  connect(cancel_button_, &QPushButton::clicked, this, [this] { jobs_.cancel(); });
  job_timer_ = new QTimer(this);
  job_timer_->setInterval(50);
  connect(job_timer_, &QTimer::timeout, this, &ReviewWorkspace::pollJob);

  connect(pair_combo_, &QComboBox::currentIndexChanged, this, [this](int) {
    if (!updating_) refreshOverview();
  });
  auto range_changed = [this] {
    if (!updating_) setRange(from_box_->value(), to_box_->value());
  };
  connect(from_box_, &QDoubleSpinBox::valueChanged, this, range_changed);
  connect(to_box_, &QDoubleSpinBox::valueChanged, this, range_changed);
  connect(gait_button_, &QPushButton::clicked, this, [this] {
    computeGait();
    tabs_->setCurrentWidget(gait_text_);
  });
  auto ask_csv = [this] {
    if (!hasSession()) return;
    const QFileInfo fi(path_);
    const QString suggestion =
        fi.dir().filePath(fi.completeBaseName() +
                          QString("_%1-%2s.csv").arg(from_s_, 0, 'f', 0).arg(to_s_, 0, 'f', 0));
    const QString p =
        QFileDialog::getSaveFileName(this, "Export the range as CSV", suggestion, "CSV (*.csv)");
    // The dialog asked about replacing an existing file already.
    if (!p.isEmpty()) exportCsv(p, QFileInfo::exists(p));
  };
  auto ask_bids = [this] {
    if (!hasSession()) return;
    const QString d = QFileDialog::getExistingDirectory(this, "BIDS dataset folder (new or empty)");
    if (!d.isEmpty()) exportBids(d);
  };
  connect(csv_button_, &QPushButton::clicked, this, ask_csv);
  connect(csv, &QAction::triggered, this, ask_csv);
  connect(bids_button_, &QPushButton::clicked, this, ask_bids);
  connect(bids, &QAction::triggered, this, ask_bids);
  connect(report_button_, &QPushButton::clicked, this, &ReviewWorkspace::previewReport);
  connect(report, &QAction::triggered, this, &ReviewWorkspace::previewReport);
  connect(play_button_, &QPushButton::clicked, this, &ReviewWorkspace::playFromRangeStart);
  connect(play, &QAction::triggered, this, &ReviewWorkspace::playFromRangeStart);
  auto ask_annotation = [this] {
    if (!hasSession()) return;
    const bool instant = to_s_ - from_s_ < 1e-9;
    bool ok = false;
    const QString text = QInputDialog::getText(
        this, "Annotate",
        instant ? QString("Note at %1 s:").arg(from_s_, 0, 'f', 2)
                : QString("Note on %1 – %2 s:").arg(from_s_, 0, 'f', 2).arg(to_s_, 0, 'f', 2),
        QLineEdit::Normal, {}, &ok);
    if (ok) addAnnotation(text, from_s_, to_s_ - from_s_);
  };
  connect(annotate_button_, &QPushButton::clicked, this, ask_annotation);
  connect(annotate, &QAction::triggered, this, ask_annotation);
  setSessionButtonsEnabled(false);
}

void ReviewWorkspace::setSessionButtonsEnabled(bool on) {
  for (QPushButton* b : {gait_button_, csv_button_, bids_button_, report_button_, annotate_button_})
    b->setEnabled(on);
  play_button_->setEnabled(on && canPlay());
  play_button_->setToolTip(on && !canPlay()
                               ? "This session was recorded without raw samples (--no-raw): "
                                 "there is nothing to replay"
                               : "Replay the session from the range's start in the Live "
                                 "workspace (spectra, coils, health of that moment)");
}

bool ReviewWorkspace::canPlay() const {
  return overview_ && overview_->reader().layout().raw && overview_->reader().raw_frame_count() > 0;
}

bool ReviewWorkspace::playFromRangeStart() {
  if (!canPlay()) {
    message(hasSession() ? "This session holds no raw samples (recorded with --no-raw): nothing "
                           "to replay."
                         : "No session open.",
            true);
    return false;
  }
  message(QString("Playing %1 from %2 s in Live").arg(path_).arg(from_s_, 0, 'f', 2));
  emit playRequested(path_, from_s_);
  return true;
}

// ---------------------------------------------------------- background ---

bool ReviewWorkspace::startJob(const QString& what, io::JobRunner::Job work,
                               std::function<void(const io::JobOutcome&)> done) {
  if (jobs_.busy()) {
    message(QString("Busy with %1; wait for it or cancel it.")
                .arg(QString::fromStdString(jobs_.name())),
            true);
    return false;
  }
  jobs_.start(what.toStdString(), std::move(work));
  job_done_ = std::move(done);
  job_ok_ = false;
  job_progress_->setValue(0);
  job_progress_->setVisible(true);
  cancel_button_->setVisible(true);
  status_->setText(what + "…");
  job_timer_->start();
  return true;
}

void ReviewWorkspace::pollJob() {
  job_progress_->setValue(static_cast<int>(1000.0 * std::clamp(jobs_.progress(), 0.0, 1.0)));
  std::optional<io::JobOutcome> outcome = jobs_.take_outcome();
  if (!outcome) return;
  job_timer_->stop();
  job_progress_->setVisible(false);
  cancel_button_->setVisible(false);
  status_->clear();
  job_ok_ = outcome->ok && !outcome->cancelled;
  auto done = std::move(job_done_);
  job_done_ = nullptr;
  if (done) done(*outcome);
  if (outcome->cancelled) message(QString::fromStdString(outcome->name) + ": cancelled");
}

bool ReviewWorkspace::waitForJob() {
  while (jobs_.busy()) {
    QEventLoop loop;
    QTimer::singleShot(20, &loop, &QEventLoop::quit);
    loop.exec();
    if (!jobs_.running()) pollJob();
  }
  return job_ok_;
}

QLabel* ReviewWorkspace::metadataLabel(const QString& field) const {
  for (const auto& [name, label] : meta_)
    if (name == field) return label;
  return nullptr;
}

PlotWidget* ReviewWorkspace::pairPlot(int pair) const {
  if (pair < 0 || pair >= static_cast<int>(pair_plots_.size())) return nullptr;
  return pair_plots_[static_cast<std::size_t>(pair)];
}

bool ReviewWorkspace::openSession(const QString& path) {
  // The reader's checks and the overview's envelopes (half a second for an
  // hour) off the GUI thread; the annotations sidecar with them.
  auto opened = std::make_shared<std::unique_ptr<io::SessionOverview>>();
  auto notes = std::make_shared<std::vector<io::Annotation>>();
  auto notes_error = std::make_shared<QString>();
  const std::string p = path.toStdString();
  const bool started = startJob(
      "Opening " + QFileInfo(path).fileName(),
      [opened, notes, notes_error, p](const io::JobContext&) {
        *opened = std::make_unique<io::SessionOverview>(p);
        try {
          *notes = io::read_annotations(p, (*opened)->reader().created_utc());
        } catch (const std::exception& e) {
          *notes_error = QString::fromStdString(e.what());
        }
      },
      [this, path, opened, notes, notes_error](const io::JobOutcome& o) {
        if (!o.ok) {
          QString text = QString::fromStdString(o.error);
          if (!text.contains(path)) text = path + ": " + text;
          message("Cannot open " + text, true);
          return;
        }
        finishOpen(path, std::move(*opened), std::move(*notes), *notes_error);
      });
  return started && waitForJob() && path_ == path;
}

void ReviewWorkspace::finishOpen(const QString& path, std::unique_ptr<io::SessionOverview> o,
                                 std::vector<io::Annotation> annotations,
                                 QString annotation_error) {
  overview_ = std::move(o);
  path_ = path;
  annotations_ = std::move(annotations);
  addRecent(path);
  fillMetadata();
  rebuildGrid();
  updating_ = true;
  pair_combo_->clear();
  for (const auto& n : overview_->reader().layout().pair_names)
    pair_combo_->addItem(QString::fromStdString(n));
  const double t0 = overview_->first_time_s();
  const double t1 = t0 + overview_->duration_s();
  for (QDoubleSpinBox* b : {from_box_, to_box_}) b->setRange(std::floor(t0), std::ceil(t1));
  updating_ = false;
  setSessionButtonsEnabled(true);
  gait_text_->clear();
  refreshOverview();
  setRange(0.0, 10.0);
  QString note;
  if (overview_->reader().recovered())
    note = " (not closed by its writer: read-only, the rows flushed so far)";
  if (!annotation_error.isEmpty()) note += "; its annotations cannot be read: " + annotation_error;
  message(QString("Opened %1: %2 frames, %3%4")
              .arg(path)
              .arg(overview_->frame_count())
              .arg(duration_text(overview_->duration_s()))
              .arg(note),
          !annotation_error.isEmpty());
}

void ReviewWorkspace::fillMetadata() {
  const auto& r = overview_->reader();
  const auto& m = r.metadata();
  const auto& l = r.layout();
  auto set = [this](const QString& f, const QString& text) {
    if (QLabel* lab = metadataLabel(f)) lab->setText(text.isEmpty() ? "—" : text);
  };
  set("File", QFileInfo(path_).fileName());
  metadataLabel("File")->setToolTip(path_);
  set("Subject", QString::fromStdString(m.subject));
  set("Task", QString::fromStdString(m.task));
  set("Operator", QString::fromStdString(m.operator_name));
  set("Notes", QString::fromStdString(m.notes));
  set("Start", QString::fromStdString(m.start_time_utc));
  set("Duration", duration_text(overview_->duration_s()));
  set("Frames", QString("%1 (%2 frames/s)")
                    .arg(overview_->frame_count())
                    .arg(overview_->frame_period_s() > 0 ? 1.0 / overview_->frame_period_s() : 0.0,
                         0, 'f', 2));
  QStringList names;
  for (const auto& n : l.pair_names) names << QString::fromStdString(n);
  set("Pairs", QString("%1: %2").arg(l.pairs()).arg(names.join(", ")));
  set("Calibration", l.calibration_json.empty() ? "none (raw distances)" : "applied");
  const review::FrameQualityCounter& q = overview_->quality();
  set("Quality", QString("%1 % valid · %2 dropped frames · %3 coil alarms")
                     .arg(q.valid_percent_all(), 0, 'f', 1)
                     .arg(q.dropped_frames())
                     .arg(q.coil_alarms()));
  metadataLabel("Quality")->setToolTip(
      "Valid estimates of all pairs over the session; dropped frames: frames without "
      "samples (every pair 'NaN or Inf input', as the recorder writes a frame lost "
      "to an overrun); coil alarms: stretches of frames with a silent coil");
  set("End", r.end_reason().empty() ? "not closed" : QString::fromStdString(r.end_reason()));
  set("Closed", r.closed_cleanly() ? "cleanly"
                : r.recovered()    ? "recovered (writer did not close it)"
                                   : "no");
  fillEvents();
}

void ReviewWorkspace::fillEvents() {
  // The recorded events and the review's annotations, in time order.
  struct Row {
    double t;
    QString text, tip;
  };
  std::vector<Row> rows;
  for (const auto& e : overview_->events())
    rows.push_back({e.time_s, QString::fromStdString(e.label), "recorded event"});
  for (const auto& a : annotations_) {
    QString text = "✎ " + QString::fromStdString(a.label);
    if (a.duration_s > 0) text += QString(" (%1 s)").arg(a.duration_s, 0, 'f', 2);
    rows.push_back({a.onset_s, text,
                    QString("annotation by %1, %2")
                        .arg(a.author.empty() ? QString("—") : QString::fromStdString(a.author),
                             QString::fromStdString(a.created_utc))});
  }
  std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.t < b.t; });
  events_->clear();
  for (const Row& r : rows) {
    auto* item = new QListWidgetItem(QString("%1 s  %2").arg(r.t, 8, 'f', 2).arg(r.text));
    item->setData(Qt::UserRole, r.t);
    item->setToolTip(r.tip);
    events_->addItem(item);
  }
}

bool ReviewWorkspace::addAnnotation(const QString& text, double onset_s, double duration_s) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  try {
    io::Annotation a;
    a.onset_s = onset_s;
    a.duration_s = std::max(0.0, duration_s);
    a.label = text.toStdString();
    a.author =
        QSettings().value("review/author", qEnvironmentVariable("USER")).toString().toStdString();
    annotations_.push_back(
        io::append_annotation(path_.toStdString(), overview_->reader().created_utc(), a));
    fillEvents();
    message(QString("Annotated %1 s: %2 (in %3)")
                .arg(onset_s, 0, 'f', 2)
                .arg(QString::fromStdString(annotations_.back().label),
                     QString::fromStdString(io::annotations_path(path_.toStdString()))));
    return true;
  } catch (const std::exception& e) {
    message("Annotation: " + QString::fromStdString(e.what()), true);
    return false;
  }
}

void ReviewWorkspace::rebuildGrid() {
  for (PlotWidget* p : pair_plots_) delete p;
  for (QLabel* l : pair_titles_) delete l;
  pair_plots_.clear();
  pair_titles_.clear();
  const auto& names = overview_->reader().layout().pair_names;
  const int cols = 4;
  for (std::size_t p = 0; p < names.size(); ++p) {
    const int row = static_cast<int>(p) / cols, col = static_cast<int>(p) % cols;
    auto* title = new QLabel(QString::fromStdString(names[p]));
    title->setAlignment(Qt::AlignCenter);
    QFont f = title->font();
    f.setBold(true);
    title->setFont(f);
    auto* plot = new PlotWidget;
    plot->setObjectName("pairPlot" + QString::fromStdString(names[p]));
    plot->addStaticCurve(kDistanceColor, "distance");
    plot->addStaticCurve(kReferenceColor, "reference", true);
    plot->setYAuto(true, 0.02);
    plot->setYTickCount(4);
    plot->setYLabel("m");
    plot->setMinimumHeight(120);
    grid_->addWidget(title, 2 * row, col);
    grid_->addWidget(plot, 2 * row + 1, col);
    grid_->setRowStretch(2 * row + 1, 1);
    pair_plots_.push_back(plot);
    pair_titles_.push_back(title);
  }
}

void ReviewWorkspace::setOverviewPair(int pair) {
  if (pair >= 0 && pair < pair_combo_->count()) pair_combo_->setCurrentIndex(pair);
  refreshOverview();
}

void ReviewWorkspace::refreshOverview() {
  if (!overview_) return;
  const int pair = std::max(0, pair_combo_->currentIndex());
  const std::int64_t n = overview_->frame_count();
  const double t0 = overview_->first_time_s(), period = overview_->frame_period_s();
  std::vector<double> x, lo, hi;
  const auto e =
      overview_->distance_envelope(static_cast<std::size_t>(pair), 0, n, kOverviewColumns);
  if (!e.min.empty()) {
    const std::size_t cols = e.min.size();
    for (std::size_t c = 0; c < cols; ++c)
      x.push_back(t0 + (static_cast<double>(c) + 0.5) * static_cast<double>(n) /
                           static_cast<double>(cols) * period);
    lo = e.min;
    hi = e.max;
  } else {
    // Fewer than a pyramid block per column: the frames themselves, at
    // most kOverviewColumns columns of their min and max (drawing only).
    const auto w = overview_->reader().read_frames(0, n);
    const auto& d = w.distance_m.at(static_cast<std::size_t>(pair));
    const std::size_t frames = w.time_s.size();
    const std::size_t cols = std::min<std::size_t>(frames, kOverviewColumns);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t c = 0; c < cols; ++c) {
      const std::size_t a = frames * c / cols, b = frames * (c + 1) / cols;
      double mn = nan, mx = nan;
      for (std::size_t i = a; i < b; ++i) {
        if (!std::isfinite(d[i])) continue;
        mn = std::isnan(mn) ? d[i] : std::min(mn, d[i]);
        mx = std::isnan(mx) ? d[i] : std::max(mx, d[i]);
      }
      x.push_back(0.5 * (w.time_s[a] + w.time_s[b - 1]));
      lo.push_back(mn);
      hi.push_back(mx);
    }
  }
  overview_columns_ = static_cast<int>(x.size());
  overview_plot_->setCurveData(overview_min_, x, lo);
  overview_plot_->setCurveData(overview_max_, x, hi);
  overview_plot_->setXRange(t0, t0 + std::max(overview_->duration_s(), 1e-3));
  refreshMarkers();
}

void ReviewWorkspace::refreshMarkers() {
  overview_plot_->clearMarkers();
  overview_plot_->addVerticalMarker(from_s_, QColor(0x2c, 0xa0, 0x2c), "from", Qt::SolidLine);
  overview_plot_->addVerticalMarker(to_s_, QColor(0x2c, 0xa0, 0x2c), "to", Qt::SolidLine);
  overview_plot_->refresh();
}

void ReviewWorkspace::setRange(double from_s, double to_s) {
  if (!overview_) {
    from_s_ = from_s;
    to_s_ = to_s;
    return;
  }
  const double lo = std::min(0.0, overview_->first_time_s());
  const double hi = overview_->first_time_s() + overview_->duration_s();
  if (!std::isfinite(from_s)) from_s = lo;
  if (!std::isfinite(to_s)) to_s = hi;
  if (to_s < from_s) std::swap(from_s, to_s);
  from_s = std::clamp(from_s, lo, hi);
  to_s = std::clamp(to_s, lo, hi);
  from_s_ = from_s;
  to_s_ = to_s;
  updating_ = true;
  from_box_->setValue(from_s_);
  to_box_->setValue(to_s_);
  updating_ = false;
  refreshRange();
  refreshMarkers();
}

void ReviewWorkspace::refreshRange() {
  const auto& layout = overview_->reader().layout();
  const std::size_t pairs = layout.pair_names.size();
  // Frames with from <= time_s <= to (as the CSV export and the gait job
  // select them); one frame of margin either side, then filtered by time.
  const std::int64_t first = std::max<std::int64_t>(0, overview_->frame_at(from_s_) - 1);
  const std::int64_t last = std::min(overview_->frame_count(), overview_->frame_at(to_s_) + 2);
  const io::SessionWindow w =
      overview_->reader().read_frames(first, std::max<std::int64_t>(0, last - first));
  const auto& t = w.time_s;
  const std::size_t a =
      static_cast<std::size_t>(std::lower_bound(t.begin(), t.end(), from_s_) - t.begin());
  const std::size_t b =
      static_cast<std::size_t>(std::upper_bound(t.begin(), t.end(), to_s_) - t.begin());
  const std::size_t n = b > a ? b - a : 0;
  range_frames_ = static_cast<std::int64_t>(n);

  stats_.assign(pairs, {});
  max_abs_error_.assign(pairs, std::numeric_limits<double>::quiet_NaN());
  valid_frames_.assign(pairs, 0);
  std::vector<std::vector<std::int64_t>> by_reason(pairs,
                                                   std::vector<std::int64_t>(kReasonCodes + 1, 0));
  const bool reference = overview_->has_reference();
  std::vector<double> x, y;
  for (std::size_t p = 0; p < pairs; ++p) {
    const auto& d = w.distance_m[p];
    const auto& r = w.reason[p];
    for (std::size_t i = a; i < b; ++i) {
      const std::uint8_t code = r[i];
      by_reason[p][code < kReasonCodes ? code : kReasonCodes] += 1;
      if (code == 0) ++valid_frames_[p];
    }
    if (reference && p < w.reference_distance_m.size() && !w.reference_distance_m[p].empty()) {
      const auto& ref = w.reference_distance_m[p];
      const std::span<const double> est(d.data() + a, n), truth(ref.data() + a, n);
      stats_[p] = calibration::pair_error_stats(est, truth, calibration::kDefaultMaxDistance_m);
      // max |error| over the samples pair_error_stats counts.
      double m = -1.0;
      for (std::size_t i = 0; i < n; ++i)
        if (std::isfinite(est[i]) && std::isfinite(truth[i]) &&
            truth[i] <= calibration::kDefaultMaxDistance_m)
          m = std::max(m, std::abs(est[i] - truth[i]));
      if (m >= 0.0) max_abs_error_[p] = m;
    }
    // The grid.
    if (p < pair_plots_.size()) {
      PlotWidget* plot = pair_plots_[p];
      decimate(t, d, a, b, x, y);
      plot->setCurveData(distanceCurve(), x, y);
      if (reference && p < w.reference_distance_m.size() && !w.reference_distance_m[p].empty()) {
        decimate(t, w.reference_distance_m[p], a, b, x, y);
      } else {
        x.clear();
        y.clear();
      }
      plot->setCurveData(referenceCurve(), x, y);
      plot->setXRange(from_s_, to_s_ > from_s_ ? to_s_ : from_s_ + 1e-3);
      plot->refresh();
    }
  }

  // The table.
  QStringList header = {"Pair", "Frames", "Valid %"};
  for (std::uint8_t c = 1; c < kReasonCodes; ++c)
    header << QString("n/a: %1").arg(QString::fromStdString(io::reason_text(c)));
  header << "n/a: other";
  if (reference)
    header << "Samples"
           << "MAE cm"
           << "Bias cm"
           << "RMSE cm"
           << "Max |error| cm";
  stats_table_->clear();
  stats_table_->setColumnCount(static_cast<int>(header.size()));
  stats_table_->setHorizontalHeaderLabels(header);
  stats_table_->setRowCount(static_cast<int>(pairs));
  for (std::size_t p = 0; p < pairs; ++p) {
    int col = 0;
    auto put = [&](const QString& text) {
      auto* item = new QTableWidgetItem(text);
      if (col > 0) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      stats_table_->setItem(static_cast<int>(p), col++, item);
    };
    put(QString::fromStdString(layout.pair_names[p]));
    put(QString::number(n));
    put(n ? QString::number(100.0 * static_cast<double>(valid_frames_[p]) / static_cast<double>(n),
                            'f', 1)
          : "n/a");
    for (std::uint8_t c = 1; c <= kReasonCodes; ++c) put(QString::number(by_reason[p][c]));
    if (reference) {
      const auto& s = stats_[p];
      put(QString::number(s.count));
      put(cm(s.mae_m));
      put(cm(s.mean_error_m));
      put(cm(s.rmse_m));
      put(cm(max_abs_error_[p]));
    }
  }
  stats_table_->resizeColumnsToContents();
  status_->setText(
      QString("Range %1 – %2 s: %3 frames").arg(from_s_, 0, 'f', 2).arg(to_s_, 0, 'f', 2).arg(n));
}

bool ReviewWorkspace::computeGait() {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  io::GaitOptions o;
  o.session_path = path_.toStdString();
  o.from_s = from_s_;
  o.to_s = to_s_;
  auto text = std::make_shared<std::string>();
  const double from = from_s_, to = to_s_;
  if (!startJob(
          "Gait parameters",
          [o, text](const io::JobContext&) { *text = io::format_gait_report(io::run_gait(o)); },
          [this, text, from, to](const io::JobOutcome& r) {
            if (!r.ok) {
              gait_text_->setPlainText("Gait parameters: " + QString::fromStdString(r.error));
              message(QString::fromStdString(r.error), true);
              return;
            }
            gait_text_->setPlainText(QString::fromStdString(*text));
            message(
                QString("Gait parameters of %1 – %2 s").arg(from, 0, 'f', 2).arg(to, 0, 'f', 2));
          }))
    return false;
  return waitForJob();
}

bool ReviewWorkspace::exportCsv(const QString& path, bool force) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  io::CsvExportOptions o;
  o.session_path = path_.toStdString();
  o.out_path = path.toStdString();
  o.force = force;
  o.from_s = from_s_;
  o.to_s = to_s_;
  auto result = std::make_shared<io::CsvExportResult>();
  if (!startJob(
          "CSV export", [o, result](const io::JobContext&) { *result = io::export_csv(o); },
          [this, path, result](const io::JobOutcome& r) {
            if (!r.ok) {
              message("CSV export: " + QString::fromStdString(r.error), true);
              return;
            }
            QString text = QString("Wrote %1 (%2 rows)").arg(path).arg(result->rows);
            for (const auto& w : result->warnings) text += "; " + QString::fromStdString(w);
            message(text);
          }))
    return false;
  return waitForJob();
}

bool ReviewWorkspace::exportBids(const QString& dir, bool force) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  const std::string session = path_.toStdString(), out = dir.toStdString();
  auto result = std::make_shared<io::BidsExportResult>();
  auto notes = std::make_shared<std::vector<std::string>>();
  if (!startJob(
          "BIDS export",
          [session, out, force, result, notes](const io::JobContext&) {
            // As `metrack export --bids`: the stride events and the
            // annotations with the recorded events.
            io::BidsExportOptions o;
            o.sessions.push_back(io::bids_session_input(session, notes.get()));
            o.out_dir = out;
            o.force = force;
            *result = io::export_bids(o);
          },
          [this, dir, result, notes](const io::JobOutcome& r) {
            if (!r.ok) {
              message("BIDS export: " + QString::fromStdString(r.error), true);
              return;
            }
            QString text =
                QString("Wrote the BIDS dataset %1 (%2 files)").arg(dir).arg(result->files.size());
            for (const auto& w : *notes) text += "; " + QString::fromStdString(w);
            for (const auto& w : result->warnings) text += "; " + QString::fromStdString(w);
            message(text);
          }))
    return false;
  return waitForJob();
}

io::ClinicianReportOptions ReviewWorkspace::reportOptions() const {
  io::ClinicianReportOptions o;
  o.session_path = path_.toStdString();
  o.from_s = from_s_;
  o.to_s = to_s_;
  return o;
}

bool ReviewWorkspace::exportReport(const QString& path, bool force) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  // The name is checked before the session is read: a refused name costs nothing.
  try {
    check_report_output(path.toStdString(), {path_.toStdString()}, force);
  } catch (const std::exception& e) {
    message("Clinician report: " + QString::fromStdString(e.what()), true);
    return false;
  }
  const io::ClinicianReportOptions o = reportOptions();
  auto report = std::make_shared<io::ClinicianReport>();
  if (!startJob(
          "Clinician report",
          [o, report](const io::JobContext&) { *report = io::build_clinician_report(o); },
          [this, path, force, report](const io::JobOutcome& r) {
            if (!r.ok) {
              message("Clinician report: " + QString::fromStdString(r.error), true);
              job_ok_ = false;
              return;
            }
            // Drawn on the GUI thread: the plots are widgets.
            try {
              write_report_pdf(*report, path.toStdString(), force);
              message(QString("Wrote the clinician report %1 (%2 pages)")
                          .arg(path)
                          .arg(report_page_count(*report)));
            } catch (const std::exception& e) {
              message("Clinician report: " + QString::fromStdString(e.what()), true);
              job_ok_ = false;
            }
          }))
    return false;
  return waitForJob();
}

void ReviewWorkspace::previewReport() {
  if (!overview_) {
    message("No session open.", true);
    return;
  }
  const io::ClinicianReportOptions o = reportOptions();
  auto report = std::make_shared<io::ClinicianReport>();
  startJob(
      "Clinician report",
      [o, report](const io::JobContext&) { *report = io::build_clinician_report(o); },
      [this, report](const io::JobOutcome& r) {
        if (!r.ok) {
          message("Clinician report: " + QString::fromStdString(r.error), true);
          return;
        }
        auto* dialog = new ReportPreviewDialog(std::move(*report), this);
        dialog->setObjectName("reportPreview");
        dialog->setAttribute(Qt::WA_DeleteOnClose);
        dialog->show();
      });
}

QStringList ReviewWorkspace::recentFiles() const {
  return QSettings().value("review/recent").toStringList();
}

void ReviewWorkspace::addRecent(const QString& path) {
  QStringList list = recentFiles();
  const QString abs = QFileInfo(path).absoluteFilePath();
  list.removeAll(abs);
  list.prepend(abs);
  while (list.size() > kRecentCount) list.removeLast();
  QSettings().setValue("review/recent", list);
  refreshRecentMenu();
}

void ReviewWorkspace::refreshRecentMenu() {
  recent_menu_->clear();
  const QStringList list = recentFiles();
  for (const QString& p : list) {
    QAction* a = recent_menu_->addAction(QFileInfo(p).fileName());
    a->setToolTip(p);
    a->setStatusTip(p);
    connect(a, &QAction::triggered, this, [this, p] { openSession(p); });
  }
  recent_menu_->setEnabled(!list.isEmpty());
}

void ReviewWorkspace::message(const QString& text, bool error) {
  message_ = text;
  statusBar()->showMessage(text, error ? 0 : 8000);
}

void ReviewWorkspace::dragEnterEvent(QDragEnterEvent* event) {
  if (event->mimeData()->hasUrls())
    for (const QUrl& u : event->mimeData()->urls())
      if (u.isLocalFile() && u.toLocalFile().endsWith(".h5", Qt::CaseInsensitive)) {
        event->acceptProposedAction();
        return;
      }
}

void ReviewWorkspace::dropEvent(QDropEvent* event) {
  for (const QUrl& u : event->mimeData()->urls())
    if (u.isLocalFile() && u.toLocalFile().endsWith(".h5", Qt::CaseInsensitive)) {
      event->acceptProposedAction();
      openSession(u.toLocalFile());
      return;
    }
}

void ReviewWorkspace::closeEvent(QCloseEvent* event) {
  QSettings().setValue("review/state", saveState());
  event->accept();
}

}  // namespace metrack::ui
