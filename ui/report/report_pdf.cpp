// The clinician report as a PDF file (ui/report/report_renderer.h): the output
// rules, then the pages drawn by paint_report_page() into memory and written
// through io/output_file.h. The pages themselves are in report_renderer.cpp.
#include "ui/report/report_renderer.h"

#include <algorithm>
#include <cctype>
#include <filesystem>

#include <QBuffer>
#include <QPainter>
#include <QPdfWriter>

#include "core/error.h"
#include "io/output_file.h"
#include "ui/report/report_text.h"

namespace metrack::ui {

namespace {
using report_text::or_na;
using report_text::qs;
using report_text::readable_utc;

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}
}  // namespace

void check_report_output(const std::string& path, const std::vector<std::string>& inputs,
                         bool force) {
  // The rules first (never an input, an existing file only when forced), so
  // that the session itself is refused by that rule whatever it is named.
  io::check_output_path(path, inputs, force, io::FileKind::kAny, "clinician report");
  if (lower_extension(path) != ".pdf")
    throw Error("clinician report " + path + ": a PDF needs a .pdf name");
}

void write_report_pdf(const io::ClinicianReport& report, const std::string& path, bool force,
                      const std::vector<std::string>& inputs) {
  if (path.empty()) throw Error("clinician report: no output file given");
  std::vector<std::string> all_inputs = inputs;
  if (!report.session_path.empty()) all_inputs.push_back(report.session_path);
  check_report_output(path, all_inputs, force);
  io::OutputFile out(path, all_inputs, force, io::FileKind::kAny, "clinician report");

  // Into memory, then through write_text(): QPdfWriter reports no write
  // errors (a full disk would leave a truncated PDF unnoticed), the stream
  // write_text() checks does.
  QBuffer buffer;
  buffer.open(QIODevice::WriteOnly);
  {
    QPdfWriter writer(&buffer);
    writer.setPageSize(QPageSize(QPageSize::A4));
    writer.setPageOrientation(QPageLayout::Portrait);
    writer.setPageMargins(QMarginsF(0, 0, 0, 0), QPageLayout::Point);
    writer.setResolution(300);  // the device unit; text and plots are vectors anyway
    writer.setTitle(QString("Gait analysis report: %1, %2")
                        .arg(or_na(report.subject), readable_utc(report.start_time_utc)));
    writer.setCreator("metrack " + qs(report.report_version));
    QPainter painter;
    if (!painter.begin(&writer)) throw Error(path + ": the PDF writer did not start");
    const QRectF page(0, 0, writer.width(), writer.height());
    const int pages = report_page_count(report);
    for (int i = 0; i < pages; ++i) {
      if (i > 0) writer.newPage();
      paint_report_page(painter, page, report, i);
    }
    painter.end();
  }
  buffer.close();
  io::write_text(out, buffer.data().toStdString());
  out.commit();
}

}  // namespace metrack::ui
