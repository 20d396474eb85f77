#pragma once
// Live's choice of a reference from motion capture (docs/user/lsl.md#reference-from-motion-capture):
// an LSL stream of rigid bodies by name and the mapping of its bodies to the rig's nodes
// (BODY=NODE,...), remembered per rig (QSettings, keyed by the rig's fingerprint). While
// checked, Live shows that stream's reference and the estimates' error instead of the
// source's own reference. Opens nothing itself: LiveWorkspace::start() connects.
#include <string>

#include <QGroupBox>
#include <QLabel>
#include <QLineEdit>

#include "io/lsl/reference_inlet.h"

namespace metrack::ui {

class LslReferencePanel : public QGroupBox {
  Q_OBJECT
 public:
  explicit LslReferencePanel(QWidget* parent = nullptr);
  bool wanted() const { return isChecked(); }
  void setWanted(bool on) { setChecked(on); }
  void setStream(const QString& name) { stream_->setText(name); }
  void setMap(const QString& map) { map_->setText(map); }
  QString map() const { return map_->text().trimmed(); }
  // The inlet's options; throws metrack::Error for an empty name or a malformed map.
  lsl::ReferenceInletOptions options() const;
  // The map remembered for the rig of this fingerprint (empty: none), and remembering it.
  static QString rememberedMap(const std::string& rig_fingerprint);
  static void rememberMap(const std::string& rig_fingerprint, const QString& map);
  void setStatus(const QString& text, bool problem);

 private:
  QLineEdit* stream_ = nullptr;
  QLineEdit* map_ = nullptr;
  QLabel* status_ = nullptr;
};

}  // namespace metrack::ui
