#pragma once
// Draws the clinician report (io/export/clinician_report.h) on A4 portrait
// pages with QPainter, and writes it as a PDF (QPdfWriter) whose text is text
// (selectable, searchable, pdftotext reads it). The same paint_report_page()
// draws the studio's preview (into a QImage) and the PDF, so what the
// preview shows is what is saved.
//
// Page 1: header, data quality, the gait parameters left vs right with the
// symmetry index (the gait CSV's strings, verbatim), the knee pairs' stride-
// normalized mean +- SD curves (left red, right blue, the gait-report
// convention). Page 2: a 10 s trace of the knee pairs' distances with the
// stride events, the session's events, notes and warnings.
//
// Needs a QApplication (the plots are QCustomPlot widgets, rendered off
// screen); the command line creates one with the offscreen platform.
// Thread notes: GUI thread only (QWidget, QFont).
#include <string>
#include <vector>

#include <QImage>
#include <QRectF>

#include "io/export/clinician_report.h"

class QPainter;

namespace metrack::ui {

// A4 in PostScript points (1/72 inch): the page's own coordinates.
inline constexpr double kA4WidthPt = 595.2756;
inline constexpr double kA4HeightPt = 841.8898;

// Pages the report has (two: the layout is fixed and long event lists are
// cut with a count of what is left out).
int report_page_count(const io::ClinicianReport& report);

// Draws page `page` (0 = the first) into `page_rect`, a rectangle of the
// painter's current coordinates with A4's aspect (e.g. the device's whole
// page in device pixels, or a QImage's rect): the page is scaled to fill it.
void paint_report_page(QPainter& painter, const QRectF& page_rect,
                       const io::ClinicianReport& report, int page);

// Where paint_report_page() puts the stride-curve plot on the first page (its
// data area, inside the axes), in page_rect's coordinates: for tests that
// look at the curves' pixels.
QRectF report_curve_plot_rect(const QRectF& page_rect);

// A page as an image of `width_px` pixels' width (A4's aspect), white
// background, antialiased: the preview's pages.
QImage render_report_page(const io::ClinicianReport& report, int page, int width_px);

// The checks write_report_pdf() makes before it draws, for a caller that
// wants them before building the report (it reads the session): `path` is
// not one of `inputs` (also with force), exists only when forced, and is
// named .pdf. Throws metrack::Error naming the path.
void check_report_output(const std::string& path, const std::vector<std::string>& inputs,
                         bool force);

// Writes the PDF (A4 portrait, 300 dpi, title and creator set) through
// io::OutputFile: refused before anything is drawn when `path` is one of
// `inputs` or the report's session (also with force), exists without force,
// or is not named .pdf; rendered to memory, then written to a temporary
// file that is renamed onto `path`. Throws metrack::Error naming the path.
void write_report_pdf(const io::ClinicianReport& report, const std::string& path, bool force,
                      const std::vector<std::string>& inputs = {});

}  // namespace metrack::ui
