// JobRunner (io/jobs/job_runner.h): a job runs off the caller's thread, its
// progress is visible, Cancel reaches it through the stop token, an exception
// becomes an outcome with its message, and the destructor never leaves a
// thread behind.
#include "io/jobs/job_runner.h"

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>

#include <gtest/gtest.h>

#include "core/error.h"

namespace metrack::io {
namespace {

using namespace std::chrono_literals;

// Polls as the studio's timer does; fails the test rather than hanging.
JobOutcome wait_for(JobRunner& runner) {
  const auto deadline = std::chrono::steady_clock::now() + 10s;
  while (std::chrono::steady_clock::now() < deadline) {
    if (auto out = runner.take_outcome()) return *out;
    std::this_thread::sleep_for(1ms);
  }
  ADD_FAILURE() << "job did not finish";
  return {};
}

TEST(JobRunner, RunsOffTheCallersThreadAndReportsItsOutcome) {
  JobRunner runner;
  std::thread::id job_thread;
  int result = 0;
  runner.start("sum", [&](const JobContext& job) {
    job_thread = std::this_thread::get_id();
    for (int i = 1; i <= 10; ++i) {
      result += i;
      job.progress(i / 10.0);
    }
  });
  const JobOutcome out = wait_for(runner);
  EXPECT_TRUE(out.ok);
  EXPECT_FALSE(out.cancelled);
  EXPECT_EQ(out.name, "sum");
  EXPECT_EQ(result, 55);
  EXPECT_NE(job_thread, std::this_thread::get_id());
  EXPECT_DOUBLE_EQ(runner.progress(), 1.0);
  EXPECT_FALSE(runner.busy());
  EXPECT_FALSE(runner.take_outcome().has_value());  // once
}

TEST(JobRunner, CancelReachesTheJobThroughItsStopToken) {
  JobRunner runner;
  std::atomic<bool> started{false};
  int blocks = 0;
  runner.start("endless", [&](const JobContext& job) {
    started = true;
    while (!job.stop_requested()) {
      ++blocks;
      std::this_thread::sleep_for(1ms);
    }
  });
  while (!started) std::this_thread::sleep_for(1ms);
  EXPECT_TRUE(runner.running());
  EXPECT_FALSE(runner.take_outcome().has_value());  // not while it runs
  runner.cancel();
  const JobOutcome out = wait_for(runner);
  EXPECT_TRUE(out.ok);
  EXPECT_TRUE(out.cancelled);
  EXPECT_GT(blocks, 0);
}

TEST(JobRunner, AnExceptionBecomesTheOutcomesMessage) {
  JobRunner runner;
  runner.start("bad", [](const JobContext&) { throw Error("rig.json: no coils"); });
  const JobOutcome out = wait_for(runner);
  EXPECT_FALSE(out.ok);
  EXPECT_EQ(out.error, "rig.json: no coils");
  // The runner is free for the next job.
  bool ran = false;
  runner.start("next", [&](const JobContext&) { ran = true; });
  EXPECT_TRUE(wait_for(runner).ok);
  EXPECT_TRUE(ran);
}

TEST(JobRunner, OneJobAtATime) {
  JobRunner runner;
  std::atomic<bool> release{false};
  runner.start("first", [&](const JobContext&) {
    while (!release) std::this_thread::sleep_for(1ms);
  });
  EXPECT_THROW(runner.start("second", [](const JobContext&) {}), Error);
  release = true;
  EXPECT_EQ(wait_for(runner).name, "first");
}

TEST(JobRunner, TheDestructorStopsAndJoinsARunningJob) {
  std::atomic<bool> stopped{false};
  {
    JobRunner runner;
    runner.start("endless", [&](const JobContext& job) {
      while (!job.stop_requested()) std::this_thread::sleep_for(1ms);
      stopped = true;
    });
  }
  EXPECT_TRUE(stopped);
}

TEST(JobContext, APartMapsItsRangeIntoTheWhole) {
  double last = -1.0;
  const JobContext whole({}, [&](double f) { last = f; });
  const JobContext second_half = whole.part(0.5, 1.0);
  second_half.progress(0.0);
  EXPECT_DOUBLE_EQ(last, 0.5);
  second_half.part(0.5, 1.0).progress(0.5);  // 3/4 of the second half
  EXPECT_DOUBLE_EQ(last, 0.875);
  std::stop_source stop;
  const JobContext stoppable(stop.get_token(), nullptr);
  stop.request_stop();
  EXPECT_TRUE(stoppable.stop_requested());
  EXPECT_FALSE(stoppable.unstoppable().stop_requested());
  stoppable.progress(0.3);  // no sink: nothing happens
}

}  // namespace
}  // namespace metrack::io
