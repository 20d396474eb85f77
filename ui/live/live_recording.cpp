// The Live workspace's recordings (ui/live/live_workspace.h): the record dialog,
// starting and stopping a session target on the running engine, the events marked in
// it and the summary logged when it closes. The rest of the workspace is in
// live_workspace.cpp.
#include "ui/live/live_workspace.h"

#include <exception>

#include <QDateTime>
#include <QDialog>
#include <QFileInfo>
#include <QSettings>

#include "ui/live/byte_text.h"
#include "ui/live/record_dialog.h"

namespace metrack::ui {

void LiveWorkspace::showRecordDialog() {
  RecordDialog dialog(record_folder_, this);
  // The last recording's subject, task and operator, also after a restart.
  QSettings settings;
  io::SessionMetadata last;
  last.subject = settings.value("record/subject").toString().toStdString();
  last.task = settings.value("record/task").toString().toStdString();
  last.operator_name = settings.value("record/operator").toString().toStdString();
  dialog.setRemembered(last);
  const io::Source& source = acquisition_.source();
  if (source.device) dialog.setChannels(source.rig, source.device->info().input_channels);
  if (dialog.exec() != QDialog::Accepted) return;
  record_folder_ = dialog.folder();
  const io::SessionMetadata chosen = dialog.metadata();
  settings.setValue("record/subject", QString::fromStdString(chosen.subject));
  settings.setValue("record/task", QString::fromStdString(chosen.task));
  settings.setValue("record/operator", QString::fromStdString(chosen.operator_name));
  startRecording(dialog.path(), chosen, dialog.recordRaw(), dialog.allChannels());
}

bool LiveWorkspace::startRecording(const QString& path, const io::SessionMetadata& metadata,
                                   bool raw, bool all_channels) {
  if (recording()) {
    reportError("Record", "A recording is already running.");
    return false;
  }
  if (!running() && !start()) return false;
  tick();
  io::RecordingRequest request;
  request.path = path.toStdString();
  request.metadata = metadata;
  request.raw = raw;
  request.all_channels = all_channels;
  try {
    acquisition_.start_recording(request);
  } catch (const std::exception& e) {
    reportError("Cannot record", QString::fromUtf8(e.what()));
    if (running()) clearViews();  // a live source runs on, from sample 0 again
    updateActions();
    return false;
  }
  clearViews();
  resetRate();
  // The engine restarted at sample 0: the LSL stamps anchor again, and the session's
  // start goes out as a marker at its sample 0.
  lsl_->engineRestarted();
  lsl_->markStart("session start: " + QFileInfo(path).fileName().toStdString());
  record_folder_ = QFileInfo(path).absolutePath();
  log(QString("Recording to %1 (subject '%2', task '%3'); the streams restarted so that the "
              "session starts at sample 0: the views start again")
          .arg(path, QString::fromStdString(metadata.subject),
               QString::fromStdString(metadata.task)));
  updateActions();
  updateStatus();
  return true;
}

void LiveWorkspace::stopRecording() {
  if (!recording()) return;
  tick();
  const io::RecordingSummary summary = acquisition_.stop_recording();  // closed when it returns
  lsl_->markStop("session stop: " + summary.end_reason, summary.frames);
  lsl_->engineRestarted();
  logRecording(summary);
  if (running()) {
    clearViews();  // a live source runs on, from sample 0 again
    log("The streams restarted without a recording: the views start again.");
  }
  resetRate();
  updateActions();
  updateStatus();
}

void LiveWorkspace::logRecording(const io::RecordingSummary& r) {
  log(QString("Recording closed: %1 — %2 frames (%3 s), %4, end reason '%5'%6")
          .arg(QString::fromStdString(r.path))
          .arg(r.frames)
          .arg(r.duration_s, 0, 'f', 1)
          .arg(format_bytes(static_cast<double>(r.bytes)))
          .arg(QString::fromStdString(r.end_reason))
          .arg(r.closed_cleanly ? "" : " — NOT closed cleanly"));
  if (!r.closed_cleanly)
    reportError(
        "Recording",
        QString("%1 was not closed cleanly: %2")
            .arg(QString::fromStdString(r.path),
                 QString::fromStdString(r.close_error.empty() ? r.end_reason : r.close_error)));
}

void LiveWorkspace::onAcquisitionEvent(const io::AcquisitionEvent& ev) {
  if (ev.recording) {
    lsl_->markStop("session stop: " + ev.recording->end_reason, ev.recording->frames);
    logRecording(*ev.recording);
  }
  if (ev.kind != io::AcquisitionEvent::Kind::kNone) lsl_->runStopped();
  switch (ev.kind) {
    case io::AcquisitionEvent::Kind::kStopped:
      log("Stopped.");
      break;
    case io::AcquisitionEvent::Kind::kFailed:
      reportError("Acquisition stopped", QString::fromStdString(ev.message));
      break;
    case io::AcquisitionEvent::Kind::kEnded:
      log("Source ended: " + QString::fromStdString(ev.message.empty() ? "stopped" : ev.message));
      break;
    case io::AcquisitionEvent::Kind::kNone:
      break;
  }
  updateActions();
  updateStatus();
}

void LiveWorkspace::markEvent(const QString& label) {
  if (!recording() || !acquisition_.engine()) {
    log("Events go into a recording: start one first.");
    return;
  }
  // The time the session stores (the engine's newest frame, a little ahead
  // of the last one drawn).
  const double t = acquisition_.engine()->add_event(label.toStdString());
  lsl_->pushEvent(t, label.toStdString());
  grid_->addEventMarker(t, label);
  log(QString("Event '%1' at %2 s").arg(label).arg(t, 0, 'f', 3));
}

void LiveWorkspace::markReplayedEvents(double up_to_s) {
  // A replayed session's own events, marked as the replay passes them.
  const auto& replay_events = acquisition_.source().replayed_events;
  while (next_replay_event_ < replay_events.size() &&
         replay_events[next_replay_event_].time_s <= up_to_s) {
    const auto& e = replay_events[next_replay_event_++];
    grid_->addEventMarker(e.time_s, QString::fromStdString(e.label));
    log(QString("Recorded event '%1' at %2 s")
            .arg(QString::fromStdString(e.label))
            .arg(e.time_s, 0, 'f', 2));
  }
}

}  // namespace metrack::ui
