#pragma once
// The Record dialog: folder and file name of the session (a unique default,
// session-YYYYMMDD-HHMMSS.h5; an existing file is refused, never
// overwritten), subject, task, operator and notes (stored in the session's
// metadata), whether raw samples are recorded and of which channels (the
// rig's, or every channel of the device), with the data rate that costs.
#include <QCheckBox>
#include <QDateTime>
#include <QDialog>
#include <QLabel>
#include <QLineEdit>
#include <QPlainTextEdit>

#include <optional>

#include "core/rig.h"
#include "io/session_h5/session_types.h"

namespace metrack::ui {

class RecordDialog : public QDialog {
  Q_OBJECT
 public:
  explicit RecordDialog(const QString& folder, QWidget* parent = nullptr);

  // session-YYYYMMDD-HHMMSS.h5 in `folder`, with -2, -3, ... appended if
  // that name is taken.
  static QString proposeName(const QString& folder, const QDateTime& when);
  // Empty if the choice is acceptable, else why not (shown to the user).
  QString problem() const;

  QString path() const;
  QString folder() const { return folder_->text(); }
  io::SessionMetadata metadata() const;
  bool recordRaw() const { return raw_->isChecked(); }
  bool allChannels() const { return all_channels_->isChecked(); }
  // The rig and the channel count the device delivers: the data rate shown
  // (io/record/session_record.h stored_input_channels).
  void setChannels(const Rig& rig, int device_channels);
  QString dataRateText() const { return rate_->text(); }

  void setFileName(const QString& name) { name_->setText(name); }
  void setSubject(const QString& s) { subject_->setText(s); }
  // Subject, task and operator of the last recording (the notes are each
  // recording's own and start empty).
  void setRemembered(const io::SessionMetadata& last);

  void accept() override;

 private:
  QLineEdit* folder_ = nullptr;
  QLineEdit* name_ = nullptr;
  QLineEdit* subject_ = nullptr;
  QLineEdit* task_ = nullptr;
  QLineEdit* operator_ = nullptr;
  QPlainTextEdit* notes_ = nullptr;
  QCheckBox* raw_ = nullptr;
  QCheckBox* all_channels_ = nullptr;
  QLabel* rate_ = nullptr;
  std::optional<Rig> rig_;
  int device_channels_ = 0;
  void updateRate();
};

}  // namespace metrack::ui
