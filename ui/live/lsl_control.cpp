#include "ui/live/lsl_control.h"

#include <exception>

#include <QComboBox>
#include <QDialog>
#include <QDialogButtonBox>
#include <QFormLayout>
#include <QLineEdit>
#include <QMessageBox>
#include <QSettings>

#include "core/error.h"
#include "io/lsl/net.h"

namespace metrack::ui {

LslControl::LslControl(QWidget* parent)
    : QObject(parent),
      parent_(parent),
      toggle_(new QAction("Stream to LSL", parent)),
      settings_(new QAction("LSL settings…", parent)),
      label_(new QLabel(parent)) {
  toggle_->setObjectName("lslAction");
  toggle_->setCheckable(true);
  toggle_->setChecked(false);  // off at every start: LSL has no authentication
  toggle_->setToolTip(
      "Serve the distances, events and poses as Lab Streaming Layer streams while a source runs "
      "(LabRecorder, other instruments). No authentication: a lab network only.");
  settings_->setObjectName("lslSettingsAction");
  label_->setObjectName("lslStatus");
  label_->setStyleSheet("QLabel { background: #1e64c8; color: white; padding: 1px 6px; }");
  label_->hide();
  QSettings s;
  options_.names.prefix = s.value("lsl/prefix", "metrack").toString().toStdString();
  try {
    options_.network.scope = lsl::parse_scope(s.value("lsl/scope", "machine").toString().toStdString(), "lsl/scope");
  } catch (const std::exception&) {
    options_.network.scope = lsl::Scope::kMachine;  // a damaged setting: the safe one
  }
  options_.network.listen_address = s.value("lsl/address").toString().toStdString();
  connect(toggle_, &QAction::toggled, this, [this](bool on) {
    if (!on) {
      if (streams_) emit message("LSL: streaming off");
      streams_.reset();
    } else if (run_) {
      serve();
    } else {
      emit message("LSL: on; the streams start with the source");
    }
    refresh();
  });
  connect(settings_, &QAction::triggered, this, &LslControl::showSettings);
}

LslControl::~LslControl() = default;

void LslControl::setOptions(const io::LslLiveOptions& options) {
  options_ = options;
  QSettings s;
  s.setValue("lsl/prefix", QString::fromStdString(options_.names.prefix));
  s.setValue("lsl/scope", QString(lsl::scope_name(options_.network.scope)));
  s.setValue("lsl/address", QString::fromStdString(options_.network.listen_address));
  if (streams_) {
    streams_.reset();
    serve();
  }
  refresh();
}

void LslControl::setEnabled(bool on) { toggle_->setChecked(on); }

void LslControl::serve() {
  if (!run_ || !enabled()) return;
  try {
    streams_ = std::make_unique<io::LiveLslStreams>(run_->rig, run_->estimator, run_->calibration_json, options_);
  } catch (const std::exception& e) {
    streams_.reset();
    const QString why = QString::fromUtf8(e.what());
    toggle_->setChecked(false);
    emit failed("Cannot serve the LSL streams: " + why);
    return;
  }
  QStringList names;
  for (const std::string& n : streams_->stream_names()) names << QString::fromStdString(n);
  emit message(QString("LSL: serving %1 (scope %2, address %3)")
                   .arg(names.join(", "), lsl::scope_name(options_.network.scope),
                        options_.network.listen_address.empty()
                            ? QStringLiteral("default")
                            : QString::fromStdString(options_.network.listen_address)));
}

void LslControl::runStarted(const Rig& rig, const std::string& estimator, const std::string& calibration_json) {
  streams_.reset();
  run_ = Run{rig, estimator, calibration_json};
  serve();
  refresh();
}

void LslControl::engineRestarted() {
  if (streams_) streams_->restart();
}

void LslControl::runStopped() {
  run_.reset();
  streams_.reset();
  refresh();
}

void LslControl::pushResult(const FrameResult& result) {
  if (streams_) streams_->push_result(result);
}

void LslControl::pushEvent(double time_s, const std::string& label) {
  if (streams_) streams_->push_event(time_s, label);
}

void LslControl::markStart(const std::string& label) {
  if (streams_) streams_->mark_start(label);
}

void LslControl::markStop(const std::string& label, std::int64_t frames) {
  if (streams_) streams_->mark_stop(label, frames);
}

void LslControl::refresh() {
  label_->setVisible(enabled());
  if (!enabled()) return;
  if (!streams_) {
    label_->setText("LSL: on, starts with the source");
    return;
  }
  for (const std::string& note : streams_->take_notes()) emit message("LSL: " + QString::fromStdString(note));
  const int n = streams_->consumers();
  // Short: the status bar is full at 1366 pixels; the rest is in the tooltip.
  label_->setText(QString("LSL: %1, %2 consumer%3")
                      .arg(QString::fromStdString(streams_->stream_names().front()))
                      .arg(n)
                      .arg(n == 1 ? "" : "s"));
  QStringList names;
  for (const std::string& name : streams_->stream_names()) names << QString::fromStdString(name);
  label_->setToolTip(QString("Streaming %1 to Lab Streaming Layer (scope %2); %3 consumer%4 of the "
                             "distances; %5 samples not streamed (hand-over full)")
                         .arg(names.join(", "), lsl::scope_name(options_.network.scope))
                         .arg(n)
                         .arg(n == 1 ? "" : "s")
                         .arg(streams_->dropped()));
}

void LslControl::showSettings() {
  QDialog dialog(parent_);
  dialog.setWindowTitle("LSL settings");
  auto* form = new QFormLayout(&dialog);
  auto* prefix = new QLineEdit(QString::fromStdString(options_.names.prefix), &dialog);
  prefix->setObjectName("lslPrefix");
  auto* scope = new QComboBox(&dialog);
  scope->setObjectName("lslScope");
  scope->addItem("machine (this computer only)", "machine");
  scope->addItem("link (the local network)", "link");
  scope->addItem("site (the site's routed network)", "site");
  scope->setCurrentIndex(scope->findData(QString(lsl::scope_name(options_.network.scope))));
  auto* address = new QLineEdit(QString::fromStdString(options_.network.listen_address), &dialog);
  address->setObjectName("lslAddress");
  address->setPlaceholderText("default: 127.0.0.1 for machine, every interface otherwise");
  form->addRow("Stream name prefix", prefix);
  form->addRow("Scope", scope);
  form->addRow("Serve on IPv4 address", address);
  auto* buttons = new QDialogButtonBox(QDialogButtonBox::Ok | QDialogButtonBox::Cancel, &dialog);
  form->addRow(buttons);
  connect(buttons, &QDialogButtonBox::rejected, &dialog, &QDialog::reject);
  connect(buttons, &QDialogButtonBox::accepted, &dialog, [&] {
    const QString a = address->text().trimmed();
    if (prefix->text().trimmed().isEmpty()) {
      QMessageBox::warning(&dialog, "LSL settings", "The stream name prefix is empty.");
      return;
    }
    if (!a.isEmpty()) {
      try {
        (void)lsl::ipv4(a.toStdString(), 0);
      } catch (const std::exception& e) {
        QMessageBox::warning(&dialog, "LSL settings", QString::fromUtf8(e.what()));
        return;
      }
    }
    dialog.accept();
  });
  if (dialog.exec() != QDialog::Accepted) return;
  io::LslLiveOptions o = options_;
  o.names.prefix = prefix->text().trimmed().toStdString();
  o.network.scope = lsl::parse_scope(scope->currentData().toString().toStdString(), "scope");
  o.network.listen_address = address->text().trimmed().toStdString();
  setOptions(o);
}

}  // namespace metrack::ui
