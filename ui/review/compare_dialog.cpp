#include "ui/review/compare_dialog.h"

#include <algorithm>
#include <cmath>

#include <qcustomplot.h>
#include <QComboBox>
#include <QFileDialog>
#include <QFileInfo>
#include <QHBoxLayout>
#include <QHeaderView>
#include <QLabel>
#include <QListWidget>
#include <QMessageBox>
#include <QPushButton>
#include <QSplitter>
#include <QTableWidget>
#include <QVBoxLayout>

#include "io/export/clinician_report.h"
#include "io/normative_band.h"
#include "ui/report/report_compare.h"
#include "ui/review/review_colors.h"

namespace metrack::ui {

namespace {
// The report's leg colours (left red, right blue).
const QColor kLeft(214, 39, 40);
const QColor kRight(31, 78, 200);
}  // namespace

CompareDialog::CompareDialog(const QStringList& sessions, QWidget* parent) : QDialog(parent) {
  setWindowTitle("Compare visits");
  auto* layout = new QVBoxLayout(this);

  auto* top = new QHBoxLayout;
  list_ = new QListWidget;
  list_->setObjectName("compareSessions");
  list_->setSelectionMode(QAbstractItemView::ExtendedSelection);
  list_->setMaximumHeight(110);
  top->addWidget(list_, 1);
  auto* buttons = new QVBoxLayout;
  auto* add = new QPushButton("Add sessions…");
  auto* remove = new QPushButton("Remove");
  auto* up = new QPushButton("Earlier");
  auto* down = new QPushButton("Later");
  for (QPushButton* b : {add, remove, up, down}) buttons->addWidget(b);
  buttons->addStretch(1);
  top->addLayout(buttons);
  auto* right = new QVBoxLayout;
  right->addWidget(new QLabel("Normative band:"));
  band_ = new QComboBox;
  band_->setObjectName("compareBand");
  for (const std::string& name : io::builtin_band_names())
    band_->addItem(QString::fromStdString(name));
  band_->setCurrentText(io::kDefaultBand);
  right->addWidget(band_);
  compare_button_ = new QPushButton("Compare");
  compare_button_->setDefault(true);
  pdf_button_ = new QPushButton("Save PDF…");
  pdf_button_->setEnabled(false);
  right->addWidget(compare_button_);
  right->addWidget(pdf_button_);
  right->addStretch(1);
  top->addLayout(right);
  layout->addLayout(top);

  status_ = new QLabel("Choose two or more sessions of one subject; the first is the baseline.");
  status_->setObjectName("compareStatus");
  status_->setWordWrap(true);
  layout->addWidget(status_);

  auto* split = new QSplitter(Qt::Vertical);
  table_ = new QTableWidget;
  table_->setObjectName("compareTable");
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  table_->verticalHeader()->setVisible(false);
  table_->verticalHeader()->setDefaultSectionSize(22);
  split->addWidget(table_);
  plot_ = new QCustomPlot;
  plot_->setObjectName("comparePlot");
  plot_->setMinimumHeight(220);
  plot_->xAxis->setLabel("% of stride");
  plot_->yAxis->setLabel("knee-pair distance (cm)");
  plot_->legend->setVisible(true);
  // The curves are high mid-stride and dip at 0 and 100 %: the legend goes
  // bottom centre, where it hides none of them.
  plot_->axisRect()->insetLayout()->setInsetAlignment(0, Qt::AlignBottom | Qt::AlignHCenter);
  split->addWidget(plot_);
  split->setStretchFactor(0, 3);
  split->setStretchFactor(1, 2);
  layout->addWidget(split, 1);

  connect(add, &QPushButton::clicked, this, &CompareDialog::addSessions);
  connect(remove, &QPushButton::clicked, this, &CompareDialog::removeSelected);
  connect(up, &QPushButton::clicked, this, [this] { moveSelected(-1); });
  connect(down, &QPushButton::clicked, this, [this] { moveSelected(+1); });
  connect(compare_button_, &QPushButton::clicked, this, [this] { compare(); });
  connect(pdf_button_, &QPushButton::clicked, this, [this] {
    const QString p = QFileDialog::getSaveFileName(this, "Save comparison PDF", {},
                                                   "PDF (*.pdf)");
    // The file dialog asked about replacing an existing file already.
    if (!p.isEmpty()) savePdf(p, true);
  });
  setSessions(sessions);
  resize(1000, 720);
}

CompareDialog::~CompareDialog() = default;

QStringList CompareDialog::sessions() const {
  QStringList out;
  for (int i = 0; i < list_->count(); ++i) out << list_->item(i)->data(Qt::UserRole).toString();
  return out;
}

void CompareDialog::setSessions(const QStringList& paths) {
  list_->clear();
  for (const QString& p : paths) {
    auto* item = new QListWidgetItem(QFileInfo(p).fileName());
    item->setData(Qt::UserRole, p);
    item->setToolTip(p);
    list_->addItem(item);
  }
}

void CompareDialog::setBand(const QString& name) {
  band_->setCurrentText(name);
}

QString CompareDialog::band() const {
  return band_->currentText();
}

QString CompareDialog::status() const {
  return status_->text();
}

void CompareDialog::addSessions() {
  const QStringList picked = QFileDialog::getOpenFileNames(
      this, "Sessions to compare", {}, "metrack sessions (*.h5);;All files (*)");
  if (picked.isEmpty()) return;
  setSessions(sessions() + picked);
}

void CompareDialog::removeSelected() {
  for (QListWidgetItem* item : list_->selectedItems()) delete item;
}

void CompareDialog::moveSelected(int delta) {
  const int row = list_->currentRow();
  const int to = row + delta;
  if (row < 0 || to < 0 || to >= list_->count()) return;
  QListWidgetItem* item = list_->takeItem(row);
  list_->insertItem(to, item);
  list_->setCurrentRow(to);
}

bool CompareDialog::compare() {
  io::CompareOptions o;
  for (const QString& p : sessions()) o.session_paths.push_back(p.toStdString());
  o.band = band_->currentText().toStdString();
  try {
    result_ = io::run_compare(o);
  } catch (const std::exception& e) {
    result_.reset();
    status_->setText(QString::fromStdString(e.what()));
    pdf_button_->setEnabled(false);
    table_->clear();
    table_->setRowCount(0);
    plot_->clearGraphs();
    plot_->replot();
    return false;
  }
  showResult();
  pdf_button_->setEnabled(true);
  return true;
}

void CompareDialog::showResult() {
  const io::CompareResult& r = *result_;
  const io::CompareTable& t = r.table;
  table_->clear();
  table_->setColumnCount(static_cast<int>(t.header.size()));
  table_->setRowCount(static_cast<int>(t.rows.size()));
  QStringList heads;
  for (const auto& h : t.header) heads << QString::fromStdString(h);
  table_->setHorizontalHeaderLabels(heads);
  for (std::size_t i = 0; i < t.rows.size(); ++i)
    for (std::size_t c = 0; c < t.rows[i].size(); ++c) {
      const QString text = QString::fromStdString(t.rows[i][c]);
      auto* item = new QTableWidgetItem(text);
      if (c >= 3) item->setTextAlignment(Qt::AlignRight | Qt::AlignVCenter);
      if (text.contains("band)") || text.contains("(> MDC)")) {
        QFont f = item->font();
        f.setBold(true);
        item->setFont(f);
        item->setForeground(QColor(170, 60, 0));
      }
      table_->setItem(static_cast<int>(i), static_cast<int>(c), item);
    }
  table_->resizeColumnsToContents();

  plot_->clearGraphs();
  QVector<double> x;
  for (int k = 0; k < gait::kCurvePoints; ++k) x.push_back(k);
  const int n = static_cast<int>(r.visits.size());
  double lo = INFINITY, hi = -INFINITY;
  for (const io::CompareCurve& c : r.curves) {
    if (c.quantity != "knee-pair distance") continue;  // knee flexion: drawn with its band
    QVector<double> y;
    for (const double v : c.mean) {
      y.push_back(review_colors::kCmPerM * v);
      if (std::isfinite(v)) lo = std::min(lo, y.back()), hi = std::max(hi, y.back());
    }
    QCPGraph* g = plot_->addGraph();
    g->setData(x, y, true);
    const Qt::PenStyle style =
        c.visit == n - 1 ? Qt::SolidLine : (c.visit == 0 ? Qt::DashLine : Qt::DotLine);
    g->setPen(QPen(c.leg == "left" ? kLeft : kRight, 1.6, style));
    g->setName(QString("visit %1, %2").arg(c.visit + 1).arg(QString::fromStdString(c.leg)));
  }
  plot_->xAxis->setRange(0, 100);
  if (lo <= hi) plot_->yAxis->setRange(lo - 0.1 * (hi - lo + 0.1), hi + 0.1 * (hi - lo + 0.1));
  plot_->replot();
  QString text = QString("%1 visits of subject %2; band \u201c%3\u201d: %4.")
                     .arg(n)
                     .arg(r.subject.empty() ? QStringLiteral("(none recorded)")
                                            : QString::fromStdString(r.subject))
                     .arg(QString::fromStdString(r.band.band.name),
                          QString::fromStdString(r.band.band.title));
  bool any_mdc = false;
  for (const io::CompareRow& row : r.rows) any_mdc = any_mdc || row.mdc.has_value();
  if (!any_mdc) text += " No MDC is stated for these parameters: no difference is called real.";
  for (const std::string& w : r.warnings) text += "\nwarning: " + QString::fromStdString(w);
  status_->setText(text);
}

bool CompareDialog::savePdf(const QString& path, bool force) {
  if (!result_) {
    status_->setText("Compare first, then save the PDF.");
    return false;
  }
  try {
    const io::ClinicianReport latest = io::build_clinician_report(
        {.session_path = result_->visits.back().session_path, .band = band().toStdString()});
    write_compare_pdf(*result_, latest, path.toStdString(), force, {});
  } catch (const std::exception& e) {
    status_->setText(QString::fromStdString(e.what()));
    return false;
  }
  status_->setText(QString("Wrote %1").arg(path));
  return true;
}

}  // namespace metrack::ui
