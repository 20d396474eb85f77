#include "io/jobs/study.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <mutex>
#include <thread>

#include "core/error.h"
#include "core/estimator/field_smoother.h"
#include "core/sim/simulator.h"

namespace metrack::io {

namespace {

struct RecordingSpec {
  std::string label;
  sim::SimulationConfig config;
  double duration_s = 0;
  std::vector<std::string> keep_pairs;  // wand: its own pair
  std::string estimator = "paper";
  enum Group { kTrainA, kValA, kTrainB, kValB, kFloorA, kFloorB } group;
};

RecordingFields simulate_fields(const RecordingSpec& spec) {
  sim::Simulator simulator(spec.config);
  const Rig& rig = simulator.rig();
  const auto total = static_cast<SampleIndex>(std::llround(spec.duration_s * rig.sample_rate_hz));
  SampleIndex done = 0;
  RecordingFields rec = collect_fields(
      rig, simulator.channel_count(),
      [&](float* buffer, SampleIndex frames) {
        const SampleIndex n = std::min(frames, total - done);
        if (n > 0) simulator.render(buffer, static_cast<int>(n));
        done += n;
        return n;
      },
      spec.label, 0, {}, spec.keep_pairs, spec.estimator == "precise");
  apply_estimator(rec, spec.estimator);
  // The truth: the simulator's own trajectories at the estimates' time stamps
  // (what an ideal optical reference would give).
  std::vector<sim::NodePose> act, sen;
  const int sensors = static_cast<int>(rig.sensors.size());
  for (auto& p : rec.pairs) {
    int pair = 0;
    for (int a = 0; a < static_cast<int>(rig.actuators.size()); ++a)
      for (int s = 0; s < sensors; ++s)
        if (rig.pair_name(a, s) == p.name) pair = a * sensors + s;
    p.truth_m.resize(p.time_s.size());
    for (std::size_t n = 0; n < p.time_s.size(); ++n) {
      simulator.node_poses(p.time_s[n], act, sen);
      p.truth_m[n] = (sen[pair % sensors].position_m - act[pair / sensors].position_m).norm();
    }
  }
  return rec;
}

}  // namespace

StudyReport run_study_table1(const StudyOptions& o, const JobContext& job) {
  const auto started = std::chrono::steady_clock::now();
  if (!(o.duration_scale > 0.0)) throw Error("--duration-scale must be positive");
  estimator::parse_estimator(o.estimator);  // a bad name before any work
  std::vector<RecordingSpec> specs;
  const Rig rig = sim::default_rig();
  auto config = [&](sim::Scenario scenario, std::uint64_t seed, double speed, bool ideal) {
    sim::SimulationConfig c;
    c.motion.scenario = scenario;
    c.motion.seed = seed;
    c.motion.speed_m_per_s = speed;
    c.rig_seed = o.seed;
    c.imperfections = sim::Imperfections::preset(ideal ? "noise-only" : "default");
    return c;
  };
  const std::uint64_t base = o.seed * 1000;
  for (int a = 0, p = 0; a < 2; ++a)
    for (int s = 0; s < 4; ++s, ++p) {
      const std::string pair = rig.pair_name(a, s);
      for (int v = 0; v < 2; ++v) {  // 0 training, 1 validation
        RecordingSpec spec;
        spec.label = "wand " + pair + (v ? " validation" : " training");
        spec.config = config(sim::Scenario::kWand, base + 100 * (v + 1) + p, 1.0, false);
        spec.config.motion.wand_actuator = a;
        spec.config.motion.wand_sensor = s;
        spec.duration_s = (v ? 60.0 : 120.0) * o.duration_scale;
        spec.keep_pairs = {pair};
        spec.group = v ? RecordingSpec::kValA : RecordingSpec::kTrainA;
        specs.push_back(spec);
        if (v) {
          spec.label += " (ideal hardware)";
          spec.config.imperfections = sim::Imperfections::preset("noise-only");
          spec.group = RecordingSpec::kFloorA;
          specs.push_back(spec);
        }
      }
    }
  for (int subject = 0; subject < 5; ++subject)
    for (double speed : {0.5, 1.0}) {
      RecordingSpec spec;
      char label[64];
      std::snprintf(label, sizeof label, "subject %d, %.1f m/s", subject + 1, speed);
      spec.label = label;
      spec.config = config(sim::Scenario::kGait, base + 10 + subject, speed, false);
      spec.duration_s = 120.0 * o.duration_scale;
      const bool validation = subject >= 2;
      spec.group = validation ? RecordingSpec::kValB : RecordingSpec::kTrainB;
      specs.push_back(spec);
      if (validation) {
        spec.label += " (ideal hardware)";
        spec.config.imperfections = sim::Imperfections::preset("noise-only");
        spec.group = RecordingSpec::kFloorB;
        specs.push_back(spec);
      }
    }

  for (RecordingSpec& spec : specs) spec.estimator = o.estimator;
  // Simulate and run every recording through the frame engine, in parallel.
  std::vector<RecordingFields> recs(specs.size());
  std::mutex mutex;
  std::size_t next = 0, finished = 0;
  std::string failure;
  bool cancelled = false;
  auto worker = [&] {
    while (true) {
      std::size_t k;
      {
        std::lock_guard lock(mutex);
        if (next >= specs.size() || !failure.empty() || cancelled) return;
        k = next++;
      }
      try {
        RecordingFields r = simulate_fields(specs[k]);
        std::lock_guard lock(mutex);
        recs[k] = std::move(r);
        ++finished;
        job.progress(0.9 * static_cast<double>(finished) / specs.size());
        if (job.stop_requested()) cancelled = true;
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex);
        failure = specs[k].label + ": " + e.what();
      }
    }
  };
  std::vector<std::thread> threads;
  for (int t = 0; t < std::max(1, o.threads); ++t) threads.emplace_back(worker);
  for (auto& t : threads) t.join();
  if (!failure.empty()) throw Error(failure);
  StudyReport report;
  report.estimator = o.estimator;
  if (cancelled || job.stop_requested()) {
    report.cancelled = true;
    return report;
  }
  std::vector<const RecordingFields*> train_a, train_b, val_a, val_b, floor_a, floor_b;
  std::vector<std::string> a_pairs;
  for (std::size_t k = 0; k < specs.size(); ++k) {
    report.simulated_audio_s += specs[k].duration_s;
    switch (specs[k].group) {
      case RecordingSpec::kTrainA:
        train_a.push_back(&recs[k]);
        break;
      case RecordingSpec::kValA:
        val_a.push_back(&recs[k]);
        break;
      case RecordingSpec::kTrainB:
        train_b.push_back(&recs[k]);
        break;
      case RecordingSpec::kValB:
        val_b.push_back(&recs[k]);
        break;
      case RecordingSpec::kFloorA:
        floor_a.push_back(&recs[k]);
        break;
      case RecordingSpec::kFloorB:
        floor_b.push_back(&recs[k]);
        break;
    }
  }
  const double range = 0.6;
  auto row = [&](const std::string& label, const CalibrationFile* cal,
                 const std::vector<const RecordingFields*>& va,
                 const std::vector<const RecordingFields*>& vb) {
    StudyRow r;
    r.label = label;
    // A wand recording keeps only its own pair, so every pair it has counts.
    r.a = summarize(evaluate_recordings(va, cal, range), cal != nullptr);
    r.b = summarize(evaluate_recordings(vb, cal, range), cal != nullptr);
    return r;
  };
  TrainOptions topt;
  topt.method = o.method;
  topt.max_distance_m = range;
  topt.threads = o.threads;
  topt.stop = job.stop_token();
  std::vector<std::string> warnings;
  StudyRow none = row("without training", nullptr, val_a, val_b);
  none.paper_a_mean_cm = 1.4, none.paper_a_max_cm = 2.4, none.paper_b_mean_cm = 1.0,
  none.paper_b_max_cm = 1.8;
  const CalibrationFile cal_a = train_calibration(train_a, topt, &warnings);
  job.progress(0.93);
  const CalibrationFile cal_b = train_calibration(train_b, topt, &warnings);
  job.progress(0.96);
  std::vector<const RecordingFields*> train_ab = train_a;
  train_ab.insert(train_ab.end(), train_b.begin(), train_b.end());
  const CalibrationFile cal_ab = train_calibration(train_ab, topt, &warnings);
  StudyRow ra = row("Scenario A", &cal_a, val_a, val_b);
  ra.paper_a_mean_cm = 1.2, ra.paper_a_max_cm = 1.9, ra.paper_b_mean_cm = 1.0,
  ra.paper_b_max_cm = 2.9;
  StudyRow rb = row("Scenario B", &cal_b, val_a, val_b);
  rb.paper_a_mean_cm = 1.5, rb.paper_a_max_cm = 2.5, rb.paper_b_mean_cm = 0.4,
  rb.paper_b_max_cm = 1.2;
  StudyRow rab = row("Scenarios A and B", &cal_ab, val_a, val_b);
  rab.paper_a_mean_cm = 1.1, rab.paper_a_max_cm = 1.4, rab.paper_b_mean_cm = 0.4,
  rab.paper_b_max_cm = 1.0;
  for (auto* r : {&none, &ra, &rb, &rab}) r->has_paper = true;
  StudyRow floor = row("noise only (ideal hardware)", nullptr, floor_a, floor_b);
  report.rows = {none, ra, rb, rab, floor};
  job.progress(1.0);
  report.cancelled = job.stop_requested();
  report.seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return report;
}

std::string format_table1(const StudyReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line,
                "Table 1 on the simulated rig (%.0f s of simulated audio, %.1f s; --estimator "
                "%s). MAE in cm, validation recordings; paper's figures in brackets.\n",
                r.simulated_audio_s, r.seconds, r.estimator.c_str());
  out += line;
  std::snprintf(line, sizeof line, "%-30s %15s %15s %15s %15s\n", "training", "A mean MAE",
                "A max MAE", "B mean MAE", "B max MAE");
  out += line;
  for (const auto& row : r.rows) {
    auto cell = [&](double v_m, double paper_cm) {
      char c[40];
      if (row.has_paper)
        std::snprintf(c, sizeof c, "%.2f [%.1f]", 100 * v_m, paper_cm);
      else
        std::snprintf(c, sizeof c, "%.2f", 100 * v_m);
      return std::string(c);
    };
    std::snprintf(line, sizeof line, "%-30s %15s %15s %15s %15s\n", row.label.c_str(),
                  cell(row.a.mean_m, row.paper_a_mean_cm).c_str(),
                  cell(row.a.max_m, row.paper_a_max_cm).c_str(),
                  cell(row.b.mean_m, row.paper_b_mean_cm).c_str(),
                  cell(row.b.max_m, row.paper_b_max_cm).c_str());
    out += line;
  }
  return out;
}

}  // namespace metrack::io
