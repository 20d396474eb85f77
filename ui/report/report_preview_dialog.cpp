#include "ui/report/report_preview_dialog.h"

#include <filesystem>
#include <utility>

#include <QDialogButtonBox>
#include <QFileDialog>
#include <QGuiApplication>
#include <QLabel>
#include <QPixmap>
#include <QPushButton>
#include <QScreen>
#include <QScrollArea>
#include <QVBoxLayout>

#include "ui/report/report_renderer.h"

namespace metrack::ui {

namespace {
// The preview's page width in logical pixels: an A4 page that fits a laptop
// screen's height at about a third of its real size, readable when scrolled.
constexpr int kPreviewPageWidthPx = 760;
}  // namespace

ReportPreviewDialog::ReportPreviewDialog(io::ClinicianReport report, QWidget* parent,
                                         std::vector<std::string> inputs)
    : QDialog(parent), report_(std::move(report)), inputs_(std::move(inputs)) {
  setWindowTitle(
      QString("Clinician report: %1")
          .arg(QString::fromStdString(report_.session_name.empty() ? std::string("session")
                                                                   : report_.session_name)));
  auto* layout = new QVBoxLayout(this);
  auto* scroll = new QScrollArea(this);
  scroll->setObjectName("reportPages");
  scroll->setWidgetResizable(true);
  scroll->setBackgroundRole(QPalette::Dark);
  auto* pages = new QWidget(scroll);
  pages_layout_ = new QVBoxLayout(pages);
  pages_layout_->setSpacing(16);
  pages_layout_->setAlignment(Qt::AlignHCenter);
  scroll->setWidget(pages);
  layout->addWidget(scroll, 1);

  status_ = new QLabel(this);
  status_->setObjectName("reportStatus");
  status_->setWordWrap(true);
  layout->addWidget(status_);

  auto* buttons = new QDialogButtonBox(this);
  save_ = buttons->addButton("Save PDF\u2026", QDialogButtonBox::AcceptRole);
  save_->setObjectName("savePdfButton");
  QPushButton* close = buttons->addButton(QDialogButtonBox::Close);
  close->setObjectName("closeButton");
  // Save does not close the preview (the box's accepted() is left
  // unconnected): the user may want a second copy.
  connect(save_, &QPushButton::clicked, this, &ReportPreviewDialog::onSaveClicked);
  connect(close, &QPushButton::clicked, this, &QDialog::reject);
  layout->addWidget(buttons);

  showPages();
  resize(kPreviewPageWidthPx + 80, 900);
}

int ReportPreviewDialog::pageCount() const {
  return report_page_count(report_);
}

void ReportPreviewDialog::showPages() {
  // Rendered at the screen's pixel ratio so that the text is sharp on HiDPI.
  const QScreen* screen = QGuiApplication::primaryScreen();
  const double ratio = screen ? screen->devicePixelRatio() : 1.0;
  for (int i = 0; i < pageCount(); ++i) {
    QImage image = render_report_page(report_, i, static_cast<int>(kPreviewPageWidthPx * ratio));
    image.setDevicePixelRatio(ratio);
    auto* label = new QLabel;
    label->setObjectName(QString("reportPage%1").arg(i));
    label->setPixmap(QPixmap::fromImage(image));
    label->setFrameShape(QFrame::Box);
    pages_layout_->addWidget(label, 0, Qt::AlignHCenter);
  }
}

bool ReportPreviewDialog::savePdf(const QString& path, bool force) {
  try {
    write_report_pdf(report_, path.toStdString(), force, inputs_);
    last_message_ = QString("Saved %1 (%2 pages)").arg(path).arg(pageCount());
    status_->setText(last_message_);
    return true;
  } catch (const std::exception& e) {
    last_message_ = QString::fromUtf8(e.what());
    status_->setText("Not saved: " + last_message_);
    return false;
  }
}

void ReportPreviewDialog::onSaveClicked() {
  // Beside the session, named after it: walk1.h5 -> walk1-report.pdf.
  std::filesystem::path suggestion = report_.session_path;
  suggestion.replace_filename(suggestion.stem().string() + "-report.pdf");
  const QString path =
      QFileDialog::getSaveFileName(this, "Save the clinician report",
                                   QString::fromStdString(suggestion.string()), "PDF (*.pdf)");
  if (path.isEmpty()) return;
  // The file dialog has asked whether to replace an existing file; a yes
  // there is the force. The session itself stays refused (write_report_pdf).
  savePdf(path, true);
}

}  // namespace metrack::ui
