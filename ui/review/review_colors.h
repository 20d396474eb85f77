#pragma once
// The Review workspace's curve colours, shared by its overview strip
// (review_workspace.cpp) and its distance grid (review_range.cpp).
#include <QColor>

namespace metrack::ui::review_colors {

inline const QColor kDistance(0x1f, 0x77, 0xb4);
inline const QColor kReference(0xd6, 0x27, 0x28);

}  // namespace metrack::ui::review_colors
