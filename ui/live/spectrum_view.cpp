#include "ui/live/spectrum_view.h"

#include <algorithm>
#include <cmath>

#include <QHBoxLayout>
#include <QLabel>
#include <QSplitter>
#include <QVBoxLayout>

#include "ui/widgets/elided_label.h"

namespace metrack::ui {

namespace {
// Curve colours (Okabe-Ito, distinguishable with colour-vision deficiency).
const QColor kCurveColors[SpectrumView::kMaxChannels] = {
    QColor(0, 114, 178), QColor(213, 94, 0), QColor(0, 158, 115),
    QColor(204, 121, 167), QColor(230, 159, 0), QColor(86, 180, 233)};
const QColor kCarrierColor(130, 130, 130);
}  // namespace

SpectrumView::SpectrumView(const Rig& rig, int input_channels, QWidget* parent)
    : QWidget(parent), rig_(rig) {
  auto* outer = new QVBoxLayout(this);
  outer->setContentsMargins(4, 4, 4, 4);
  auto* bar = new QHBoxLayout();
  bar->addWidget(new QLabel("Averaging:", this));
  average_ = new QComboBox(this);
  average_->setObjectName("spectrumAveraging");
  for (double s : {0.5, 1.0, 2.0, 5.0, 10.0}) average_->addItem(QString("%1 s").arg(s), s);
  average_->setCurrentIndex(2);
  average_->setToolTip("Welch average over the newest N seconds (16384-point Blackman-Harris segments, 50 % overlap)");
  bar->addWidget(average_);
  bar->addSpacing(12);
  bar->addWidget(new QLabel("Band:", this));
  band_ = new QComboBox(this);
  band_->setObjectName("spectrumBand");
  band_->addItem("6–9 kHz");
  band_->addItem("carriers (7.35–7.75 kHz)");
  bar->addWidget(band_);
  resonances_ = new QCheckBox("mark resonances", this);
  resonances_->setChecked(true);
  bar->addWidget(resonances_);
  info_ = new ElidedLabel(QString(), this);
  info_->setStyleSheet("color: gray");
  info_->setToolTip("Grey dashed: carriers. Dotted, in a curve's colour: that element's resonance (rig fc).");
  bar->addSpacing(12);
  bar->addWidget(info_, 1);
  outer->addLayout(bar);

  auto* split = new QSplitter(Qt::Horizontal, this);
  list_ = new QListWidget(split);
  list_->setObjectName("spectrumChannels");
  list_->setToolTip(QString("Input channels to show (up to %1)").arg(kMaxChannels));
  for (int c = 0; c < input_channels; ++c) {
    auto* item = new QListWidgetItem(channelName(c), list_);
    item->setData(Qt::UserRole, c);
    item->setFlags(item->flags() | Qt::ItemIsUserCheckable);
    item->setCheckState(Qt::Unchecked);
  }
  list_->setMinimumWidth(list_->sizeHintForColumn(0) + 30);
  plot_ = new PlotWidget(split);
  plot_->setXLabel("frequency (Hz)");
  plot_->setYLabel("ASD (V/√Hz)");
  plot_->setLogY(true);
  plot_->setInteractive(true);
  plot_->setLegendVisible(true);
  for (int i = 0; i < kMaxChannels; ++i) {
    plot_->addStaticCurve(kCurveColors[i], QString());
    plot_->setCurveVisible(i, false);
  }
  curve_channel_.assign(kMaxChannels, -1);
  split->addWidget(list_);
  split->addWidget(plot_);
  split->setStretchFactor(1, 1);
  split->setSizes({240, 1000});
  outer->addWidget(split, 1);

  connect(list_, &QListWidget::itemChanged, this, [this](QListWidgetItem*) {
    const auto ch = selectedChannels();
    // Beyond kMaxChannels the newest tick is undone.
    if (static_cast<int>(ch.size()) > kMaxChannels) {
      setSelectedChannels(std::vector<int>(ch.begin(), ch.begin() + kMaxChannels));
      return;
    }
    rebuildMarkers();
    emit channelsChanged(ch);
  });
  connect(average_, &QComboBox::currentIndexChanged, this,
          [this] { emit averagingChanged(averageSeconds()); });
  connect(band_, &QComboBox::currentIndexChanged, this, [this] {
    applyBand();
    rebuildMarkers();
  });
  connect(resonances_, &QCheckBox::toggled, this, [this] { rebuildMarkers(); });
  applyBand();
  plot_->setYRange(1e-9, 1e-3);
}

QString SpectrumView::channelName(int c) const {
  for (const auto& s : rig_.sensors)
    for (const auto& e : s.elements)
      if (e.input_channel == c)
        return QString("ch %1 · %2.%3 (fc %4 Hz)")
            .arg(c)
            .arg(QString::fromStdString(s.name))
            .arg(QChar(e.axis))
            .arg(e.center_frequency_hz, 0, 'f', 1);
  for (const auto& a : rig_.actuators)
    for (const auto& coil : a.coils)
      if (coil.current_channel == c)
        return QString("ch %1 · shunt %2.%3 (%4 Hz)")
            .arg(c)
            .arg(QString::fromStdString(a.name))
            .arg(QChar(coil.axis))
            .arg(coil.frequency_hz, 0, 'f', 0);
  return QString("ch %1 · unused").arg(c);
}

std::vector<int> SpectrumView::selectedChannels() const {
  std::vector<int> out;
  for (int i = 0; i < list_->count(); ++i)
    if (list_->item(i)->checkState() == Qt::Checked) out.push_back(list_->item(i)->data(Qt::UserRole).toInt());
  return out;
}

void SpectrumView::setSelectedChannels(const std::vector<int>& channels) {
  const QSignalBlocker block(list_);
  for (int i = 0; i < list_->count(); ++i) {
    const int c = list_->item(i)->data(Qt::UserRole).toInt();
    const bool on = std::find(channels.begin(), channels.end(), c) != channels.end();
    list_->item(i)->setCheckState(on ? Qt::Checked : Qt::Unchecked);
  }
  rebuildMarkers();
  emit channelsChanged(selectedChannels());
}

double SpectrumView::averageSeconds() const { return average_->currentData().toDouble(); }

void SpectrumView::setAverageSeconds(double s) {
  const int i = average_->findData(s);
  if (i >= 0) average_->setCurrentIndex(i);
}

void SpectrumView::applyBand() {
  if (band_->currentIndex() == 1)
    plot_->setXRange(7350.0, 7750.0);
  else
    plot_->setXRange(6000.0, 9000.0);
  plot_->refresh();
}

void SpectrumView::rebuildMarkers() {
  plot_->clearMarkers();
  // Labels only where they do not overlap: 50 Hz apart over 3 kHz they would.
  const bool labels = band_->currentIndex() == 1;
  for (const auto& a : rig_.actuators)
    for (const auto& c : a.coils)
      plot_->addVerticalMarker(c.frequency_hz, kCarrierColor,
                               labels ? QString("%1.%2 %3 Hz")
                                            .arg(QString::fromStdString(a.name))
                                            .arg(QChar(c.axis))
                                            .arg(c.frequency_hz, 0, 'f', 0)
                                      : QString());
  const auto ch = selectedChannels();
  for (std::size_t i = 0; i < ch.size() && i < static_cast<std::size_t>(kMaxChannels); ++i) {
    plot_->setCurveName(static_cast<int>(i), channelName(ch[i]));
    if (!resonances_->isChecked()) continue;
    for (const auto& s : rig_.sensors)
      for (const auto& e : s.elements)
        if (e.input_channel == ch[i])
          plot_->addVerticalMarker(
              e.center_frequency_hz, kCurveColors[i],
              labels ? QString("%1.%2 fc").arg(QString::fromStdString(s.name)).arg(QChar(e.axis)) : QString(),
              Qt::DotLine);
  }
  plot_->refresh();
}

void SpectrumView::showSpectra(const live::SpectrumMonitor& spectra) {
  const auto& f = spectra.frequency_hz();
  const auto& ch = spectra.channels();
  double lo = INFINITY, hi = 0.0;
  for (int i = 0; i < kMaxChannels; ++i) {
    const bool used = i < static_cast<int>(ch.size());
    plot_->setCurveVisible(i, used);
    if (!used) continue;
    const auto& asd = spectra.asd_v_per_rthz(i);
    plot_->setCurveData(i, f, asd);
    plot_->setCurveName(i, channelName(ch[static_cast<std::size_t>(i)]));
    for (double v : asd)
      if (v > 0.0) {
        lo = std::min(lo, v);
        hi = std::max(hi, v);
      }
  }
  // Whole decades, so the axis holds still while the spectra move.
  if (hi > 0.0) {
    const int dlo = static_cast<int>(std::floor(std::log10(lo)));
    const int dhi = static_cast<int>(std::ceil(std::log10(hi)));
    if (dlo != decade_lo_ || dhi != decade_hi_) {
      decade_lo_ = dlo;
      decade_hi_ = std::max(dhi, dlo + 1);
      plot_->setYRange(std::pow(10.0, decade_lo_), std::pow(10.0, decade_hi_));
    }
  }
  info_->setText(spectra.segments() > 0
                     ? QString("%1 segments · %2 Hz bins · grey dashed: carriers · dotted: resonances (fc)")
                           .arg(spectra.segments())
                           .arg(spectra.bin_hz(), 0, 'f', 2)
                     : QString("collecting %1 s…").arg(spectra.average_s(), 0, 'f', 1));
  plot_->refresh();
}

}  // namespace metrack::ui
