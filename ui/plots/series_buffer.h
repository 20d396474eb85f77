#pragma once
// A time series for plotting, bounded in length (oldest samples drop out):
// the data model that panels fill and plot widgets draw (as PlotJuggler's
// PlotDataBase), knowing nothing of the plot library. NaN values are kept:
// an invalid estimate is a visible gap, not a dropped point.
#include <cstddef>
#include <deque>
#include <utility>

namespace metrack::ui {

class SeriesBuffer {
 public:
  explicit SeriesBuffer(std::size_t capacity) : capacity_(capacity) {}
  void append(double t, double value) {
    points_.emplace_back(t, value);
    while (points_.size() > capacity_) points_.pop_front();
  }
  void clear() { points_.clear(); }
  const std::deque<std::pair<double, double>>& points() const { return points_; }
  bool empty() const { return points_.empty(); }
  double last_time() const { return points_.empty() ? 0.0 : points_.back().first; }
  double last_value() const { return points_.empty() ? 0.0 : points_.back().second; }

 private:
  std::size_t capacity_;
  std::deque<std::pair<double, double>> points_;
};

}  // namespace metrack::ui
