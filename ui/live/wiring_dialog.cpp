#include "ui/live/wiring_dialog.h"

#include <algorithm>
#include <cmath>

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QHeaderView>
#include <QVBoxLayout>

#include "io/output_file.h"

namespace metrack::ui {

namespace {

QString db_text(double v) {
  return std::isfinite(v) ? QString::number(v, 'f', 1) : QString("-inf");
}

QColor verdict_colour(bool agrees) { return agrees ? QColor("#0b7d2b") : QColor("#c81e1e"); }

}  // namespace

WiringDialog::WiringDialog(const io::CheckWiringOptions& options, QWidget* parent)
    : QDialog(parent), slot_(std::make_shared<std::optional<io::CheckWiringResult>>()) {
  setObjectName("wiringDialog");
  setWindowTitle("Wiring check");
  resize(1100, 620);
  auto* v = new QVBoxLayout(this);
  summary_ = new QLabel("Playing a tone on each coil's output in turn…", this);
  summary_->setObjectName("wiringSummary");
  summary_->setWordWrap(true);
  v->addWidget(summary_);
  progress_ = new QProgressBar(this);
  progress_->setRange(0, 1000);
  v->addWidget(progress_);
  table_ = new QTableWidget(0, 6, this);
  table_->setObjectName("wiringTable");
  table_->setHorizontalHeaderLabels(
      {"Coil", "Output", "Shunt input", "Level on shunt (dBFS)", "Loudest other input", "Verdict"});
  table_->horizontalHeader()->setSectionResizeMode(QHeaderView::ResizeToContents);
  table_->horizontalHeader()->setStretchLastSection(true);
  table_->verticalHeader()->setVisible(false);
  table_->setEditTriggers(QAbstractItemView::NoEditTriggers);
  v->addWidget(table_, 2);
  lines_ = new QPlainTextEdit(this);
  lines_->setObjectName("wiringLines");
  lines_->setReadOnly(true);
  lines_->setLineWrapMode(QPlainTextEdit::WidgetWidth);
  v->addWidget(lines_, 3);
  auto* buttons = new QDialogButtonBox(this);
  cancel_ = buttons->addButton("Cancel", QDialogButtonBox::RejectRole);
  save_ = buttons->addButton("Save report…", QDialogButtonBox::ActionRole);
  save_->setObjectName("wiringSave");
  save_->setEnabled(false);
  auto* close = buttons->addButton(QDialogButtonBox::Close);
  v->addWidget(buttons);
  connect(cancel_, &QPushButton::clicked, this, [this] { runner_.cancel(); });
  connect(close, &QPushButton::clicked, this, &QDialog::accept);
  connect(save_, &QPushButton::clicked, this, [this] {
    const QString f = QFileDialog::getSaveFileName(this, "Wiring report", "wiring.json",
                                                   "Wiring report (*.json)");
    if (!f.isEmpty()) saveReport(f);
  });

  auto slot = slot_;
  runner_.start("check wiring", [options, slot](const io::JobContext& job) {
    *slot = io::check_wiring(options, job);
  });
  connect(&timer_, &QTimer::timeout, this, &WiringDialog::poll);
  timer_.start(100);
}

WiringDialog::~WiringDialog() {
  runner_.cancel();
}

void WiringDialog::poll() {
  progress_->setValue(static_cast<int>(std::lround(runner_.progress() * 1000.0)));
  auto outcome = runner_.take_outcome();
  if (!outcome) return;
  timer_.stop();
  cancel_->setEnabled(false);
  done_ = true;
  if (!outcome->ok) {
    summary_->setText("The wiring check failed: " + QString::fromStdString(outcome->error));
    summary_->setStyleSheet("color: #c81e1e");
    emit finished(false);
    return;
  }
  if (!*slot_ || (*slot_)->cancelled) {
    summary_->setText("The wiring check was cancelled.");
    emit finished(false);
    return;
  }
  result_ = std::move(*slot_);
  slot_->reset();
  show_result();
  emit finished(result_->agrees());
}

void WiringDialog::show_result() {
  const io::CheckWiringResult& r = *result_;
  const wiring::WiringReport& rep = r.report;
  progress_->setValue(1000);
  const bool ok = r.agrees();
  summary_->setText(
      QString("%1 on %2 (%3 inputs, %4 outputs), rig %5")
          .arg(ok ? "The wiring agrees with the rig" : "The wiring disagrees with the rig")
          .arg(QString::fromStdString(r.device))
          .arg(r.info.input_channels)
          .arg(r.info.output_channels)
          .arg(r.rig_path.empty() ? QString("of the simulator")
                                  : QString::fromStdString(r.rig_path)));
  summary_->setStyleSheet(QString("color: %1; font-weight: bold").arg(verdict_colour(ok).name()));
  table_->setRowCount(static_cast<int>(rep.outputs.size()));
  for (std::size_t k = 0; k < rep.outputs.size(); ++k) {
    const wiring::OutputResult& o = rep.outputs[k];
    const auto shunt = static_cast<std::size_t>(o.probe.shunt_input);
    // The loudest input besides the shunt, whatever its role.
    int other = -1;
    for (int i : o.heard)
      if (i != o.probe.shunt_input) {
        other = i;
        break;
      }
    // Relative to the shunt where the shunt heard it, else as a level of its own.
    const bool on_shunt = std::find(o.heard.begin(), o.heard.end(), o.probe.shunt_input) !=
                          o.heard.end();
    QString other_text = "-";
    if (other >= 0) {
      const double level = o.level_dbfs[static_cast<std::size_t>(other)];
      other_text = QString("%1 (%2): %3")
                       .arg(other)
                       .arg(QString::fromStdString(
                           rep.inputs[static_cast<std::size_t>(other)].input.label()))
                       .arg(on_shunt ? db_text(level - o.level_dbfs[shunt]) + " dB"
                                     : db_text(level) + " dBFS");
    }
    QString verdict = wiring::to_string(o.verdict);
    if (!o.strong_crosstalk.empty()) verdict += ", crosstalk too strong";
    const QStringList cells = {QString::fromStdString(o.probe.coil_name),
                               QString::number(o.probe.output),
                               QString::number(o.probe.shunt_input),
                               db_text(o.level_dbfs[shunt]) + (on_shunt ? "" : " (not heard)"),
                               other_text, verdict};
    for (int c = 0; c < cells.size(); ++c) {
      auto* item = new QTableWidgetItem(cells[c]);
      if (c == 5) item->setForeground(verdict_colour(o.agrees()));
      table_->setItem(static_cast<int>(k), c, item);
    }
  }
  QStringList text;
  for (const auto& line : rep.lines()) text << QString::fromStdString(line);
  lines_->setPlainText(text.join("\n"));
  save_->setEnabled(true);
}

bool WiringDialog::saveReport(const QString& path) {
  if (!result_) return false;
  try {
    std::vector<std::string> inputs;
    if (!result_->rig_path.empty()) inputs.push_back(result_->rig_path);
    io::write_text_output(path.toStdString(), io::wiring_report_json(*result_), inputs, false,
                          io::FileKind::kJson, "wiring report");
    lines_->appendPlainText("\nsaved " + path);
    return true;
  } catch (const std::exception& e) {
    lines_->appendPlainText(QString("\nnot saved: %1").arg(e.what()));
    return false;
  }
}

}  // namespace metrack::ui
