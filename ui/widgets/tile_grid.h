#pragma once
// Tiles (a pair's distance, a coil's current, ...) in a grid that reflows to
// the width it gets: as many columns as tiles of their minimum width fit, at
// most `natural_columns` (e.g. the rig's sensors, so that with room enough the
// grid is the paper's Figure 5: actuators as rows, sensors as columns), and a
// vertical scroll bar when the rows do not fit. A tile is never squeezed
// below its minimum size (docs/dev/decisions/0043-layout-at-lab-screen-sizes.md).
#include <algorithm>
#include <vector>

#include <QEvent>
#include <QFrame>
#include <QGridLayout>
#include <QScrollArea>
#include <QScrollBar>
#include <QWidget>

namespace metrack::ui {

class TileGrid : public QScrollArea {
 public:
  explicit TileGrid(int natural_columns, QWidget* parent = nullptr)
      : QScrollArea(parent), natural_(std::max(1, natural_columns)) {
    setFrameShape(QFrame::NoFrame);
    setWidgetResizable(true);
    setHorizontalScrollBarPolicy(Qt::ScrollBarAlwaysOff);
    auto* content = new QWidget(this);
    grid_ = new QGridLayout(content);
    grid_->setContentsMargins(0, 0, 0, 0);
    grid_->setSpacing(6);
    setWidget(content);
  }

  // The tile's parent becomes the grid; tiles keep the order they are added in.
  void addTile(QWidget* tile) {
    tiles_.push_back(tile);
    columns_ = 0;  // place them all again
    reflow();
  }
  // Deletes every tile (and what it holds).
  void clearTiles() {
    for (QWidget* t : tiles_) delete t;
    tiles_.clear();
    columns_ = 0;
  }
  int columns() const { return columns_; }
  QWidget* content() const { return widget(); }

  // As wide as one tile, as high as one row: the rest scrolls.
  QSize minimumSizeHint() const override {
    QSize tile(0, 0);
    for (const QWidget* t : tiles_)
      tile = tile.expandedTo(t->minimumSizeHint().expandedTo(t->minimumSize()));
    return {tile.width() + verticalScrollBar()->sizeHint().width(), tile.height()};
  }
  QSize sizeHint() const override { return widget()->sizeHint(); }

 protected:
  bool viewportEvent(QEvent* e) override {
    if (e->type() == QEvent::Resize) reflow();
    return QScrollArea::viewportEvent(e);
  }

 private:
  void reflow() {
    int tile_w = 1;
    for (const QWidget* t : tiles_)
      tile_w = std::max(tile_w, std::max(t->minimumSizeHint().width(), t->minimumWidth()));
    const int spacing = grid_->horizontalSpacing();
    const int fit = (viewport()->width() + spacing) / (tile_w + spacing);
    const int columns = std::clamp(fit, 1, natural_);
    if (columns == columns_) return;
    columns_ = columns;
    for (QWidget* t : tiles_) grid_->removeWidget(t);
    const int n = static_cast<int>(tiles_.size());
    for (int i = 0; i < n; ++i) grid_->addWidget(tiles_[i], i / columns, i % columns);
    // Rows and columns left empty by a reflow keep no stretch (no space).
    const int rows = (n + columns - 1) / columns;
    for (int c = 0; c < grid_->columnCount(); ++c) grid_->setColumnStretch(c, c < columns ? 1 : 0);
    for (int r = 0; r < grid_->rowCount(); ++r) grid_->setRowStretch(r, r < rows ? 1 : 0);
  }

  int natural_;
  int columns_ = 0;
  QGridLayout* grid_ = nullptr;
  std::vector<QWidget*> tiles_;
};

}  // namespace metrack::ui
