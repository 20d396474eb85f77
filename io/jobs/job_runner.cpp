#include "io/jobs/job_runner.h"

#include "core/error.h"

namespace metrack::io {

JobRunner::~JobRunner() {
  if (thread_.joinable()) {
    thread_.request_stop();
    thread_.join();
  }
}

void JobRunner::start(std::string name, Job job) {
  if (running_.load()) throw Error(name_ + " is still running");
  if (thread_.joinable()) thread_.join();  // finished, outcome not taken: dropped
  name_ = std::move(name);
  progress_ = 0.0;
  {
    std::lock_guard lock(mutex_);
    outcome_.reset();
  }
  running_ = true;
  thread_ = std::jthread([this, job = std::move(job), name = name_](std::stop_token stop) {
    JobOutcome out;
    out.name = name;
    try {
      job(JobContext(stop, [this](double f) { progress_.store(f); }));
      out.ok = true;
    } catch (const std::exception& e) {
      out.error = e.what();
    } catch (...) {
      out.error = "failed with an unknown error";
    }
    out.cancelled = stop.stop_requested();
    {
      std::lock_guard lock(mutex_);
      outcome_ = std::move(out);
    }
    running_ = false;
  });
}

void JobRunner::cancel() {
  if (thread_.joinable()) thread_.request_stop();
}

std::optional<JobOutcome> JobRunner::take_outcome() {
  if (running_.load() || !thread_.joinable()) return std::nullopt;
  thread_.join();
  std::lock_guard lock(mutex_);
  std::optional<JobOutcome> out = std::move(outcome_);
  outcome_.reset();
  return out;
}

}  // namespace metrack::io
