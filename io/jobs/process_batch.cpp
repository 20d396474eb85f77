#include "io/jobs/process_batch.h"

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "io/output_file.h"

namespace metrack::io {

namespace {
const char* const kPlaceholders[] = {"{stem}", "{name}", "{parent}", "{dir}"};

const std::string& input_of(const ProcessOptions& o) {
  return o.audio_path.empty() ? o.session_path : o.audio_path;
}
}  // namespace

bool is_output_pattern(const std::string& pattern) {
  for (const char* p : kPlaceholders)
    if (pattern.find(p) != std::string::npos) return true;
  return false;
}

std::string expand_output_pattern(const std::string& pattern, const std::string& input) {
  const std::filesystem::path in(input);
  const std::string dir = in.has_parent_path() ? in.parent_path().string() : ".";
  const std::string parent = std::filesystem::absolute(in).parent_path().filename().string();
  std::string out;
  for (std::size_t i = 0; i < pattern.size();) {
    if (pattern[i] != '{') {
      out += pattern[i++];
      continue;
    }
    const std::size_t close = pattern.find('}', i);
    const std::string key =
        close == std::string::npos ? pattern.substr(i) : pattern.substr(i, close - i + 1);
    if (key == "{stem}")
      out += in.stem().string();
    else if (key == "{name}")
      out += in.filename().string();
    else if (key == "{parent}")
      out += parent;
    else if (key == "{dir}")
      out += dir;
    else
      throw Error("output pattern " + pattern + ": unknown " + key +
                  " (use {stem}, {name}, {parent} or {dir})");
    i += key.size();
  }
  return out;
}

std::vector<ProcessBatchResult> run_process_batch(const std::vector<ProcessOptions>& runs, int jobs,
                                                  const JobContext& job) {
  // Every output against every other and against every input, before work.
  std::vector<std::string> inputs;
  for (const ProcessOptions& o : runs) {
    inputs.push_back(input_of(o));
    if (!o.rig_path.empty()) inputs.push_back(o.rig_path);
    if (!o.calibration_path.empty()) inputs.push_back(o.calibration_path);
  }
  for (std::size_t i = 0; i < runs.size(); ++i) {
    for (std::size_t j = 0; j < i; ++j)
      if (same_path(runs[i].out_path, runs[j].out_path) ||
          (!runs[i].pose_out_path.empty() && !runs[j].pose_out_path.empty() &&
           same_path(runs[i].pose_out_path, runs[j].pose_out_path)))
        throw Error("process: " + input_of(runs[i]) + " and " + input_of(runs[j]) +
                    " would both write " + runs[i].out_path +
                    "; give --out a pattern that tells them apart ({parent}, {stem})");
    for (const std::string& in : inputs)
      if (same_path(runs[i].out_path, in))
        throw Error("process: --out " + runs[i].out_path + " is an input of the run");
  }

  std::vector<ProcessBatchResult> results(runs.size());
  for (std::size_t i = 0; i < runs.size(); ++i) {
    results[i].input = input_of(runs[i]);
    results[i].out_path = runs[i].out_path;
  }
  const int workers = std::clamp(
      jobs > 0 ? jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())), 1,
      static_cast<int>(std::max<std::size_t>(1, runs.size())));
  // Progress: the mean of the runs' own fractions.
  std::vector<double> fraction(runs.size(), 0.0);
  std::mutex progress_mutex;
  std::atomic<std::size_t> next{0};
  auto worker = [&] {
    for (std::size_t i = next++; i < runs.size(); i = next++) {
      if (job.stop_requested()) {
        results[i].report.cancelled = true;
        continue;
      }
      const JobContext part(job.stop_token(), [&, i](double f) {
        const std::lock_guard lock(progress_mutex);
        fraction[i] = f;
        double sum = 0.0;
        for (const double x : fraction) sum += x;
        job.progress(sum / static_cast<double>(fraction.size()));
      });
      try {
        results[i].report = run_process(runs[i], part);
        results[i].ok = !results[i].report.cancelled;
      } catch (const std::exception& e) {
        results[i].error = e.what();
      }
    }
  };
  std::vector<std::jthread> pool;
  for (int w = 1; w < workers; ++w) pool.emplace_back(worker);
  worker();
  pool.clear();  // joins
  return results;
}

}  // namespace metrack::io
