#include "ui/review/review_workspace.h"

#include <algorithm>
#include <cmath>

#include <QCloseEvent>
#include <QComboBox>
#include <QDockWidget>
#include <QDoubleSpinBox>
#include <QDragEnterEvent>
#include <QDropEvent>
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
#include <QStatusBar>
#include <QTabWidget>
#include <QTableWidget>
#include <QTimer>
#include <QUrl>
#include <QVBoxLayout>

#include "io/review/session_overview.h"
#include "ui/plots/plot_widget.h"
#include "ui/review/compare_dialog.h"
#include "ui/review/knee_angles_tab.h"
#include "ui/review/review_colors.h"
#include "ui/review/stride_event_editor.h"
#include "ui/widgets/tile_grid.h"

namespace metrack::ui {

namespace {

constexpr int kRecentCount = 8;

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
  QAction* gait_csv = file->addAction("Export the range's &gait CSV…");
  QAction* bids = file->addAction("Export the session as &BIDS…");
  QAction* report = file->addAction("Clinician &report of the range…");
  QMenu* review = new QMenu("&Review", this);
  QAction* play = review->addAction("&Play from the range's start");
  play->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_P));
  QAction* annotate = review->addAction("&Annotate the range…");
  annotate->setShortcut(QKeySequence(Qt::CTRL | Qt::Key_M));
  // Visits compared (ui/review/compare_dialog.h): the open session listed
  // first, the others added in the dialog; like every session item it needs
  // an open session.
  QAction* compare = review->addAction("&Compare visits…");
  compare->setObjectName("compareVisits");
  connect(compare, &QAction::triggered, this, [this] {
    CompareDialog dialog(QStringList{path_}, this);
    dialog.exec();
  });
  session_actions_ = {csv, gait_csv, bids, report, annotate, compare};
  play_action_ = play;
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
  // In a scroll area: it gives the wrapped values the height their width
  // needs (a dock does not), and scrolls on short screens.
  auto* meta_scroll = new QScrollArea;
  meta_scroll->setFrameShape(QFrame::NoFrame);
  meta_scroll->setWidgetResizable(true);
  meta_scroll->setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
  meta_scroll->setWidget(meta_widget);
  dock->setWidget(meta_scroll);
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
  gait_csv_button_ = new QPushButton("Export gait CSV…");
  gait_csv_button_->setObjectName("gaitCsvButton");
  gait_csv_button_->setToolTip(
      "The range's gait parameters as CSV, every digit (as metrack export --gait-csv)");
  bids_button_ = new QPushButton("Export BIDS…");
  bids_button_->setToolTip("The whole session as a Motion-BIDS dataset");
  report_button_ = new QPushButton("Clinician report…");
  report_button_->setObjectName("reportButton");
  report_button_->setToolTip("A one- or two-page PDF of the range, previewed before saving");
  // Two rows: in one, the seven buttons needed ~760 px beside the session dock.
  for (QPushButton* b : {play_button_, annotate_button_, gait_button_}) actions->addWidget(b);
  actions->addStretch(1);
  auto* exports = new QHBoxLayout;
  exports->addStretch(1);
  for (QPushButton* b : {csv_button_, gait_csv_button_, bids_button_, report_button_})
    exports->addWidget(b);
  v->addLayout(actions);
  v->addLayout(exports);

  overview_plot_ = new PlotWidget;
  overview_plot_->setObjectName("overviewPlot");
  overview_plot_->setMaximumHeight(160);
  overview_plot_->setYLabel("cm");
  overview_plot_->setYAuto(true, 0.02 * review_colors::kCmPerM);
  overview_min_ = overview_plot_->addStaticCurve(review_colors::kDistance, "min");
  overview_max_ = overview_plot_->addStaticCurve(review_colors::kDistance.darker(140), "max");
  v->addWidget(overview_plot_);

  auto* tabs = new QTabWidget;
  tabs_ = tabs;
  grid_ = new TileGrid(4);  // the pair plots: four columns where they fit, else fewer
  tabs->addTab(grid_, "Distances");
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
  stride_editor_ = new StrideEventEditor;
  tabs->addTab(stride_editor_, "Stride events");
  connect(stride_editor_, &StrideEventEditor::editsChanged, this, [this] { showGaitText(); });
  connect(stride_editor_, &StrideEventEditor::findEventsRequested, this, [this] { computeGait(); });
  connect(stride_editor_, &StrideEventEditor::messageChanged, this,
          [this](const QString& text, bool error) { message(text, error); });
  knee_tab_ = new KneeAnglesTab;
  tabs->addTab(knee_tab_, "Knee angles");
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
  // A typed start past the end (or end before the start) moves the other end
  // and keeps the range's width: 0-10 s with 20 typed as start becomes 20-30 s.
  connect(from_box_, &QDoubleSpinBox::valueChanged, this, [this](double from_s) {
    if (updating_) return;
    const double width_s = to_s_ - from_s_;
    setRange(from_s, from_s >= to_s_ ? from_s + width_s : to_s_);
  });
  connect(to_box_, &QDoubleSpinBox::valueChanged, this, [this](double to_s) {
    if (updating_) return;
    const double width_s = to_s_ - from_s_;
    setRange(to_s <= from_s_ ? to_s - width_s : from_s_, to_s);
  });
  connect(knee_tab_, &KneeAnglesTab::computeRequested, this, [this] { computeKneeAngles(); });
  connect(knee_tab_, &KneeAnglesTab::chooseRequested, this, [this] {
    const QString dir = path_.isEmpty() ? QString() : QFileInfo(path_).dir().path();
    const QString p = QFileDialog::getOpenFileName(
        this, "Choose the static trial (the subject standing still)", dir, "Sessions (*.h5)");
    if (!p.isEmpty()) setStaticTrial(p);
  });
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
  auto ask_gait_csv = [this] {
    if (!hasSession()) return;
    const QFileInfo fi(path_);
    const QString suggestion = fi.dir().filePath(
        fi.completeBaseName() +
        QString("_gait_%1-%2s.csv").arg(from_s_, 0, 'f', 0).arg(to_s_, 0, 'f', 0));
    const QString p = QFileDialog::getSaveFileName(this, "Export the range's gait parameters",
                                                   suggestion, "CSV (*.csv)");
    if (!p.isEmpty()) exportGaitCsv(p, QFileInfo::exists(p));
  };
  connect(gait_csv_button_, &QPushButton::clicked, this, ask_gait_csv);
  connect(gait_csv, &QAction::triggered, this, ask_gait_csv);
  connect(csv_button_, &QPushButton::clicked, this, ask_csv);
  connect(csv, &QAction::triggered, this, ask_csv);
  connect(bids_button_, &QPushButton::clicked, this, &ReviewWorkspace::askBidsExport);
  connect(bids, &QAction::triggered, this, &ReviewWorkspace::askBidsExport);
  connect(report_button_, &QPushButton::clicked, this, &ReviewWorkspace::previewReport);
  connect(report, &QAction::triggered, this, &ReviewWorkspace::previewReport);
  connect(play_button_, &QPushButton::clicked, this, &ReviewWorkspace::playFromRangeStart);
  connect(play, &QAction::triggered, this, &ReviewWorkspace::playFromRangeStart);
  auto ask_annotation = [this] {
    if (!hasSession()) return;
    if (annotationAuthor().isEmpty() && !asked_author_) {
      asked_author_ = true;
      const QString name =
          QInputDialog::getText(this, "Annotate",
                                "Your name or initials, stored as the author of your "
                                "annotations (asked once):")
              .trimmed();
      if (!name.isEmpty()) QSettings().setValue("review/author", name);
    }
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
  for (QPushButton* b : {gait_button_, csv_button_, gait_csv_button_, bids_button_, report_button_,
                         annotate_button_})
    b->setEnabled(on);
  for (QAction* a : session_actions_) a->setEnabled(on);
  play_button_->setEnabled(on && canPlay());
  play_action_->setEnabled(on && canPlay());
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
  auto edits = std::make_shared<std::vector<io::StoredStrideEdit>>();
  auto edits_error = std::make_shared<QString>();
  const std::string p = path.toStdString();
  const bool started = startJob(
      "Opening " + QFileInfo(path).fileName(),
      [opened, notes, notes_error, edits, edits_error, p](const io::JobContext&) {
        *opened = std::make_unique<io::SessionOverview>(p);
        try {
          *notes = io::read_annotations(p, (*opened)->reader().created_utc());
        } catch (const std::exception& e) {
          *notes_error = QString::fromStdString(e.what());
        }
        try {
          *edits = io::read_stride_edits(p, (*opened)->reader().created_utc());
        } catch (const std::exception& e) {
          *edits_error = QString::fromStdString(e.what());
        }
      },
      [this, path, opened, notes, notes_error, edits, edits_error](const io::JobOutcome& o) {
        if (!o.ok) {
          QString text = QString::fromStdString(o.error);
          if (!text.contains(path)) text = path + ": " + text;
          message("Cannot open " + text, true);
          return;
        }
        finishOpen(path, std::move(*opened), std::move(*notes), *notes_error);
        stride_editor_->setSession(path, overview_.get(), std::move(*edits), *edits_error);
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
  gait_range_.reset();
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
    a.author = annotationAuthor().toStdString();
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

QString ReviewWorkspace::annotationAuthor() const {
  const QSettings settings;
  const QString operator_name = settings.value("record/operator").toString().trimmed();
  return operator_name.isEmpty() ? settings.value("review/author").toString().trimmed()
                                 : operator_name;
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
