#pragma once
// The Review workspace's curve colours, shared by its overview strip
// (review_workspace.cpp), its distance grid (review_range.cpp) and its stride event editor.
#include <QColor>

namespace metrack::ui::review_colors {

inline const QColor kDistance(0x1f, 0x77, 0xb4);
// Lighter than the estimate (translucent), and drawn below it: over a long
// range its dashes would otherwise hide the estimate.
inline const QColor kReference(0xd6, 0x27, 0x28, 0x8c);

// Gait convention, as the clinician report draws them (ui/report/report_renderer.cpp):
// left red, right blue; also the stride event editor's lines (stride_event_editor.h).
inline const QColor kLeftLeg(214, 39, 40);
inline const QColor kRightLeg(31, 78, 200);

// Review shows distances in cm, as Live and the statistics do; the files
// keep metres.
inline constexpr double kCmPerM = 100.0;

}  // namespace metrack::ui::review_colors
