#pragma once
// What a long job (process, simulate, characterize, calibrate, study,
// export-audio) gets from whoever runs it: a stop token to check between
// blocks of its work, and a sink for its progress. One cancellation mechanism
// for every job and every caller: the CLI requests stop on Ctrl-C, the
// studio's JobRunner on Cancel. A job that sees the request stops at its next
// block and says so in its report (`cancelled`); what it writes goes through
// io/output_file.h, so a cancelled job leaves no partial file. Jobs report
// progress a few times a second of their own work, never per sample.
#include <functional>
#include <stop_token>
#include <utility>

namespace metrack::io {

class JobContext {
 public:
  using ProgressSink = std::function<void(double fraction)>;

  JobContext() = default;  // never stopped, progress not shown
  JobContext(std::stop_token stop, ProgressSink progress)
      : stop_(std::move(stop)), progress_(std::move(progress)) {}

  bool stop_requested() const { return stop_.stop_requested(); }
  const std::stop_token& stop_token() const { return stop_; }
  // Fraction of the job done, 0..1.
  void progress(double fraction) const {
    if (progress_) progress_(from_ + fraction * (to_ - from_));
  }
  // A part of the job: its 0..1 is [from, to] of this context's range.
  JobContext part(double from, double to) const {
    JobContext c = *this;
    c.from_ = from_ + from * (to_ - from_);
    c.to_ = from_ + to * (to_ - from_);
    return c;
  }
  // The same progress, but no stop: for a stage that must finish once begun
  // (calibrate reads its recordings whole, then stops the descents).
  JobContext unstoppable() const {
    JobContext c = *this;
    c.stop_ = {};
    return c;
  }

 private:
  std::stop_token stop_;
  ProgressSink progress_;
  double from_ = 0.0, to_ = 1.0;
};

}  // namespace metrack::io
