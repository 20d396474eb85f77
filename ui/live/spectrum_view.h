#pragma once
// Live spectra: the amplitude spectral density of the chosen input channels
// over 6-9 kHz (or the carrier band), log scale, with the carriers (grey) and
// the chosen elements' resonances (rig center_frequency_hz, in the curve's
// colour) marked. The ASDs come from live::SpectrumMonitor (Welch in core); this
// view only picks channels and the averaging span and plots the arrays.
#include <vector>

#include <QCheckBox>
#include <QComboBox>
#include <QLabel>
#include <QListWidget>
#include <QWidget>

#include "core/rig.h"
#include "core/live/spectrum_monitor.h"
#include "ui/plots/plot_widget.h"

namespace metrack::ui {

class SpectrumView : public QWidget {
  Q_OBJECT
 public:
  static constexpr int kMaxChannels = 6;

  SpectrumView(const Rig& rig, int input_channels, QWidget* parent = nullptr);

  // Plots the monitor's latest spectra (its channels() in order).
  void showSpectra(const live::SpectrumMonitor& spectra);
  std::vector<int> selectedChannels() const;
  void setSelectedChannels(const std::vector<int>& channels);
  double averageSeconds() const;
  void setAverageSeconds(double s);
  PlotWidget* plot() const { return plot_; }
  // Points of curve i after the last showSpectra (tests).
  int plottedBins(int i) const { return plot_->pointCount(i); }

 signals:
  void channelsChanged(const std::vector<int>& channels);
  void averagingChanged(double seconds);

 private:
  void rebuildMarkers();
  void applyBand();
  QString channelName(int channel) const;

  Rig rig_;
  QListWidget* list_ = nullptr;
  QComboBox* average_ = nullptr;
  QComboBox* band_ = nullptr;
  QCheckBox* resonances_ = nullptr;
  QLabel* info_ = nullptr;
  PlotWidget* plot_ = nullptr;
  std::vector<int> curve_channel_;  // channel each curve shows, -1 = unused
  int decade_lo_ = 0, decade_hi_ = 0;
};

}  // namespace metrack::ui
