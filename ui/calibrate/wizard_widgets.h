#pragma once
// Small widget helpers shared by the calibration wizard's pages: read-only
// table cells, a results table, the message line under each page, and
// centimetres as the pages print them.
#include <cmath>

#include <QHeaderView>
#include <QLabel>
#include <QString>
#include <QStringList>
#include <QTableWidget>

namespace metrack::ui::wizard {

inline QTableWidgetItem* cell(const QString& text, bool right_aligned = false) {
  auto* item = new QTableWidgetItem(text);
  item->setFlags(item->flags() & ~Qt::ItemIsEditable);
  item->setTextAlignment((right_aligned ? Qt::AlignRight : Qt::AlignLeft) | Qt::AlignVCenter);
  return item;
}

inline QTableWidget* make_table(const QStringList& headers, QWidget* parent) {
  auto* t = new QTableWidget(0, static_cast<int>(headers.size()), parent);
  t->setHorizontalHeaderLabels(headers);
  t->verticalHeader()->setVisible(false);
  t->setSelectionBehavior(QAbstractItemView::SelectRows);
  t->setSelectionMode(QAbstractItemView::SingleSelection);
  t->horizontalHeader()->setStretchLastSection(true);
  t->setAlternatingRowColors(true);
  return t;
}

inline QLabel* message_label(QWidget* parent) {
  auto* l = new QLabel(parent);
  l->setWordWrap(true);
  l->setTextInteractionFlags(Qt::TextSelectableByMouse);
  return l;
}

inline void show_message(QLabel* label, const QString& text, bool error) {
  label->setText(text);
  label->setStyleSheet(error ? "color: #b00020;" : "color: #335;");
}

// Metres as centimetres; "—" for NaN (no sample counted).
inline QString cm(double m, int decimals = 3) {
  return std::isfinite(m) ? QString::number(100.0 * m, 'f', decimals) : QString("—");
}

}  // namespace metrack::ui::wizard
