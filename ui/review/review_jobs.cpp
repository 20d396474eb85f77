// The Review workspace's background work (review_workspace.h): the job runner
// with its progress and Cancel, and what runs on it besides opening: the gait
// parameters of the range, the CSV and BIDS exports, the clinician report.
#include "ui/review/review_workspace.h"

#include <algorithm>
#include <cmath>
#include <memory>

#include <QDir>
#include <QEventLoop>
#include <QFileInfo>
#include <QLabel>
#include <QMessageBox>
#include <QPlainTextEdit>
#include <QProgressBar>
#include <QPushButton>
#include <QTimer>

#include "io/export/bids_export.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "ui/report/report_preview_dialog.h"
#include "ui/report/report_renderer.h"
#include "ui/review/bids_export_dialog.h"
#include "ui/review/stride_event_editor.h"
#include "ui/review/knee_angles_tab.h"

namespace metrack::ui {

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
bool ReviewWorkspace::computeGait() {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  io::GaitOptions o;
  o.session_path = path_.toStdString();
  o.from_s = from_s_;
  o.to_s = to_s_;
  // The stride events as the editor shows them: saved and unsaved edits.
  o.stride_edits = stride_editor_->edits();
  const int revision = stride_editor_->revision();
  o.static_path = staticTrial().toStdString();
  auto text = std::make_shared<std::string>();
  auto result = std::make_shared<io::GaitJobResult>();
  const double from = from_s_, to = to_s_;
  if (!startJob(
          "Gait parameters",
          [o, text, result](const io::JobContext&) {
            *result = io::run_gait(o);
            *text = io::format_gait_report(*result);
          },
          [this, text, result, from, to, revision](const io::JobOutcome& r) {
            if (!r.ok) {
              gait_range_.reset();
              gait_text_->setPlainText("Gait parameters: " + QString::fromStdString(r.error));
              message(QString::fromStdString(r.error), true);
              return;
            }
            gait_body_ = QString::fromStdString(*text);
            gait_range_ = {from, to};
            gait_edits_revision_ = revision;
            if (revision == stride_editor_->revision()) stride_editor_->setGait(*result);
            showGaitText();
            message(
                QString("Gait parameters of %1 – %2 s").arg(from, 0, 'f', 2).arg(to, 0, 'f', 2));
          }))
    return false;
  return waitForJob();
}

void ReviewWorkspace::showGaitText() {
  if (!gait_range_) return;
  const auto [from, to] = *gait_range_;
  const auto range = [](double a, double b) {
    return QString("%1 – %2 s").arg(a, 0, 'f', 2).arg(b, 0, 'f', 2);
  };
  // The results always say which range they belong to, and say it loudly
  // when the range has moved on since.
  const bool edits_changed = gait_edits_revision_ != stride_editor_->revision();
  const QString head =
      gaitResultsStale()
          ? "⚠ Gait parameters of " + range(from, to) +
                (edits_changed ? ", before the latest stride event edits"
                               : ", not of the range now (" + range(from_s_, to_s_) + ")") +
                ": press Gait to recompute."
          : "Gait parameters of " + range(from, to) + ".";
  gait_text_->setPlainText(head + "\n\n" + gait_body_);
}

bool ReviewWorkspace::gaitResultsStale() const {
  return gait_range_ && (std::abs(gait_range_->first - from_s_) > 1e-9 ||
                         std::abs(gait_range_->second - to_s_) > 1e-9 ||
                         gait_edits_revision_ != stride_editor_->revision());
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

bool ReviewWorkspace::exportGaitCsv(const QString& path, bool force) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  io::GaitOptions g;
  g.session_path = path_.toStdString();
  g.from_s = from_s_;
  g.to_s = to_s_;
  g.static_path = staticTrial().toStdString();
  const std::string out = path.toStdString();
  auto rows = std::make_shared<std::size_t>(0);
  if (!startJob(
          "Gait CSV export",
          [g, out, force, rows](const io::JobContext&) {
            // As `metrack export --gait-csv` (app/cli/export.cpp): the same
            // table through the same writer, so the same bytes.
            const auto table = io::gait_parameter_table(io::run_gait(g));
            std::vector<std::string> inputs{g.session_path};
            if (!g.static_path.empty()) inputs.push_back(g.static_path);
            io::write_csv_table(out, table.header, table.rows, {inputs, force});
            *rows = table.rows.size();
          },
          [this, path, rows](const io::JobOutcome& r) {
            if (!r.ok) {
              message("Gait CSV export: " + QString::fromStdString(r.error), true);
              return;
            }
            message(QString("Wrote %1 (%2 gait parameters)").arg(path).arg(*rows));
          }))
    return false;
  return waitForJob();
}

void ReviewWorkspace::askBidsExport() {
  if (!hasSession()) return;
  const QFileInfo fi(path_);
  BidsExportDialog dialog(fi.dir().filePath(fi.completeBaseName() + "_bids"), this);
  if (dialog.exec() != QDialog::Accepted) return;
  const QString dir = dialog.folder();
  const QDir d(dir);
  bool force = false;
  if (d.exists() &&
      !d.isEmpty(QDir::AllEntries | QDir::NoDotAndDotDot | QDir::Hidden | QDir::System)) {
    const auto answer = QMessageBox::question(
        this, "Export BIDS",
        QString("Replace the dataset's files in %1?\n\nFiles of the same names are replaced; "
                "other files in the folder stay as they are.")
            .arg(dir),
        QMessageBox::Yes | QMessageBox::Cancel, QMessageBox::Cancel);
    if (answer != QMessageBox::Yes) return;
    force = true;
  }
  exportBids(dir, force, dialog.datasetName(), dialog.authors());
}

bool ReviewWorkspace::exportBids(const QString& dir, bool force, const QString& dataset_name,
                                 const QStringList& authors) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  // io's own refusal names the CLI's --force; the studio asks instead
  // (askBidsExport), so a refused folder is worded for it here.
  const QDir d(dir);
  if (!force && d.exists() &&
      !d.isEmpty(QDir::AllEntries | QDir::NoDotAndDotDot | QDir::Hidden | QDir::System)) {
    message("BIDS export: " + dir +
                " holds files already. Choose a new or empty folder, or confirm replacing the "
                "dataset's files in it.",
            true);
    return false;
  }
  const std::string session = path_.toStdString(), out = dir.toStdString();
  const std::string static_path = staticTrial().toStdString();
  const std::string name = dataset_name.trimmed().toStdString();
  std::vector<std::string> author_list;
  for (const QString& a : authors)
    if (!a.trimmed().isEmpty()) author_list.push_back(a.trimmed().toStdString());
  auto result = std::make_shared<io::BidsExportResult>();
  auto notes = std::make_shared<std::vector<std::string>>();
  if (!startJob(
          "BIDS export",
          [session, out, force, name, author_list, result, notes,
           static_path](const io::JobContext&) {
            // As `metrack export --bids`: the stride events and the
            // annotations with the recorded events.
            io::BidsExportOptions o;
            o.sessions.push_back(io::bids_session_input(session, notes.get(), static_path));
            o.out_dir = out;
            o.force = force;
            o.dataset_name = name;
            o.authors = author_list;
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
  o.static_path = staticTrial().toStdString();
  return o;
}

void ReviewWorkspace::setStaticTrial(const QString& path) {
  knee_tab_->setStaticTrial(path);
}

QString ReviewWorkspace::staticTrial() const {
  return knee_tab_->staticTrial();
}

bool ReviewWorkspace::computeKneeAngles() {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  if (staticTrial().isEmpty()) {
    knee_tab_->setError("choose a static trial first (a session of the subject standing still).");
    message("Knee angles: no static trial chosen.", true);
    return false;
  }
  // As `metrack gait --session S --static T --from --to`: the same job.
  io::GaitOptions o;
  o.session_path = path_.toStdString();
  o.from_s = from_s_;
  o.to_s = to_s_;
  o.static_path = staticTrial().toStdString();
  auto result = std::make_shared<io::GaitJobResult>();
  if (!startJob(
          "Knee angles", [o, result](const io::JobContext&) { *result = io::run_gait(o); },
          [this, result](const io::JobOutcome& r) {
            if (!r.ok) {
              knee_tab_->setError(QString::fromStdString(r.error));
              message("Knee angles: " + QString::fromStdString(r.error), true);
              return;
            }
            knee_tab_->setResult(*result);
            tabs_->setCurrentWidget(knee_tab_);
            message(QString("Knee angles of %1 – %2 s")
                        .arg(result->from_s, 0, 'f', 2)
                        .arg(result->to_s, 0, 'f', 2));
          }))
    return false;
  return waitForJob();
}

bool ReviewWorkspace::exportReport(const QString& path, bool force) {
  if (!overview_) {
    message("No session open.", true);
    return false;
  }
  // The name is checked before the session is read: a refused name costs nothing.
  try {
    std::vector<std::string> inputs{path_.toStdString()};
    if (!staticTrial().isEmpty()) inputs.push_back(staticTrial().toStdString());
    check_report_output(path.toStdString(), inputs, force);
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

}  // namespace metrack::ui
