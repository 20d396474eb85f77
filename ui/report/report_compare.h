#pragma once
// The comparison page of the clinician PDF (`metrack compare --report`, the
// studio's comparison dialog): the visits of one subject, the parameters side
// by side with their differences, MDC verdicts and band (io/jobs/compare.h's
// table, verbatim), and the knee pairs' curves overlaid per visit (left red,
// right blue; the first visit dashed, the last solid). The PDF is that page
// followed by the last visit's clinician report (report_renderer.h).
//
// Needs a QApplication (QCustomPlot); GUI thread only.
#include <string>
#include <vector>

#include <QImage>
#include <QRectF>

#include "io/export/clinician_report.h"
#include "io/jobs/compare.h"

class QPainter;

namespace metrack::ui {

// The comparison page's pages in the PDF: 1 + the last visit's report.
int compare_report_page_count(const io::ClinicianReport& latest);

// Draws the comparison page into `page_rect` (A4's aspect), as
// paint_report_page() does; `page` and `pages` for its footer.
void paint_compare_page(QPainter& painter, const QRectF& page_rect,
                        const io::CompareResult& compare, int page = 0, int pages = 1);

// The comparison page as an image `width_px` wide (white, antialiased).
QImage render_compare_page(const io::CompareResult& compare, int width_px);

// Writes the PDF: the comparison page, then `latest`'s pages, with the same
// rules as write_report_pdf() (never one of `inputs`, an existing file only
// when forced, a .pdf name; written through io::OutputFile). Throws
// metrack::Error naming the path.
void write_compare_pdf(const io::CompareResult& compare, const io::ClinicianReport& latest,
                       const std::string& path, bool force,
                       const std::vector<std::string>& inputs);

}  // namespace metrack::ui
