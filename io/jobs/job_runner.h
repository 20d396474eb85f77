#pragma once
// JobRunner: runs one long job at a time off the caller's thread (the
// studio's GUI thread), with progress and cancel, on std::jthread and its
// stop token (io/jobs/job.h).
//
// Lifecycle [the owner's thread, e.g. the GUI's]:
//   start(name, job)  -> running(); the job runs on a thread of its own and gets
//                        a JobContext (stop token, progress sink)
//   progress()        fraction done, any time (an atomic the job's sink writes)
//   cancel()          requests stop; the job stops at its next block
//   take_outcome()    once the job returned or threw: its outcome, once
//   destructor        cancels and joins
// The job must not touch the owner's objects (widgets) while it runs: it
// returns its result in what it captured, read after take_outcome().
#include <atomic>
#include <functional>
#include <mutex>
#include <optional>
#include <string>
#include <thread>

#include "io/jobs/job.h"

namespace metrack::io {

struct JobOutcome {
  std::string name;
  bool ok = false;         // returned without throwing
  bool cancelled = false;  // stop had been requested
  std::string error;       // the exception's message, if it threw
};

class JobRunner {
 public:
  using Job = std::function<void(const JobContext&)>;

  JobRunner() = default;
  ~JobRunner();
  JobRunner(const JobRunner&) = delete;
  JobRunner& operator=(const JobRunner&) = delete;

  // Throws metrack::Error if a job is still running (take its outcome first).
  void start(std::string name, Job job);
  void cancel();
  bool running() const { return running_.load(); }
  bool busy() const { return thread_.joinable(); }  // running, or its outcome not taken yet
  double progress() const { return progress_.load(); }
  const std::string& name() const { return name_; }
  std::optional<JobOutcome> take_outcome();

 private:
  std::string name_;
  std::jthread thread_;
  std::atomic<bool> running_{false};
  std::atomic<double> progress_{0.0};
  std::mutex mutex_;
  std::optional<JobOutcome> outcome_;
};

}  // namespace metrack::io
