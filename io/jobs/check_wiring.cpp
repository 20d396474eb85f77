#include "io/jobs/check_wiring.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <memory>
#include <thread>

#include <nlohmann/json.hpp>

#include "core/error.h"
#include "io/device/portaudio_backend.h"
#include "io/device/portaudio_device.h"
#include "io/device/rig_channel_check.h"
#include "io/device/sim_device.h"
#include "io/input_file.h"
#include "io/json_text.h"
#include "io/rig_json.h"
#include "io/simulate_options.h"

namespace metrack::io {

namespace {

using Clock = std::chrono::steady_clock;

// Copies what the device delivers into a capture reserved before the step: the device thread
// only copies and counts (no allocation, lock or I/O). The job thread arms it, then polls.
class CaptureSink final : public DeviceSink {
 public:
  // `skip` frames are dropped first (the simulator's block rendered before the switch).
  void arm(wiring::Capture& target, std::int64_t skip) {
    target_ = &target;
    skip_ = skip;
    filled_.store(0, std::memory_order_relaxed);
    armed_.store(true, std::memory_order_release);
  }
  bool full() const { return !armed_.load(std::memory_order_acquire); }
  std::int64_t filled() const { return filled_.load(std::memory_order_relaxed); }
  void close() { closing_.store(true, std::memory_order_release); }
  bool stopped() const { return stopped_.load(std::memory_order_acquire); }
  const std::string& stop_message() const { return stop_message_; }

  void on_input(const float* x, int frames) override {
    if (!armed_.load(std::memory_order_acquire)) return;
    wiring::Capture& c = *target_;
    int n0 = 0;
    if (skip_ > 0) {
      const auto drop = static_cast<int>(std::min<std::int64_t>(skip_, frames));
      skip_ -= drop;
      n0 = drop;
    }
    std::int64_t have = filled_.load(std::memory_order_relaxed);
    const std::int64_t n = std::min<std::int64_t>(frames - n0, c.frames - have);
    if (n > 0) {
      std::copy(x + static_cast<std::ptrdiff_t>(n0) * c.channels,
                x + static_cast<std::ptrdiff_t>(n0 + n) * c.channels,
                c.samples.begin() + static_cast<std::ptrdiff_t>(have * c.channels));
      have += n;
      filled_.store(have, std::memory_order_relaxed);
    }
    if (have >= c.frames) armed_.store(false, std::memory_order_release);
  }
  void on_stopped(const StopReason& reason) override {
    stop_message_ = reason.message;
    stopped_.store(true, std::memory_order_release);
  }
  // Only devices that are not paced by hardware call this (the simulator as fast as possible):
  // it holds the simulator until the next step is armed.
  void wait_for_space(int) override {
    while (!armed_.load(std::memory_order_acquire) && !closing_.load(std::memory_order_acquire))
      std::this_thread::sleep_for(std::chrono::microseconds(200));
  }

 private:
  wiring::Capture* target_ = nullptr;
  std::int64_t skip_ = 0;
  std::atomic<std::int64_t> filled_{0};
  std::atomic<bool> armed_{false}, closing_{false}, stopped_{false};
  std::string stop_message_;
};

wiring::Capture reserve(int channels, std::int64_t frames) {
  wiring::Capture c;
  c.channels = channels;
  c.frames = frames;
  c.samples.assign(static_cast<std::size_t>(channels) * static_cast<std::size_t>(frames), 0.0f);
  return c;
}

// Waits until the armed capture is full; throws naming the device when it stopped or stalled.
void wait_full(const CaptureSink& sink, const std::string& device, const std::string& step,
               double timeout_s) {
  const auto end = Clock::now() + std::chrono::duration<double>(timeout_s);
  while (!sink.full()) {
    if (sink.stopped())
      throw Error(device + ": stopped during the " + step + ": " + sink.stop_message());
    if (Clock::now() > end)
      throw Error(device + ": only " + std::to_string(sink.filled()) + " frames in " +
                  std::to_string(timeout_s) + " s during the " + step);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
}

// The rig the device plays during one step: the acquisition constants of `rig`, and either no
// coil (the noise floor) or one actuator with the one coil played, driven at `amplitude` (full
// scale units, peak). No sensors: the device opens every input it has anyway.
Rig probe_rig(const Rig& rig, const wiring::ProbedOutput* probe, double amplitude) {
  Rig r;
  r.sample_rate_hz = rig.sample_rate_hz;
  r.frame_size = rig.frame_size;
  r.matched_filter_length = rig.matched_filter_length;
  r.input_full_scale_v = rig.input_full_scale_v;
  r.output_full_scale_v = rig.output_full_scale_v;
  r.shunt_ohm = rig.shunt_ohm;
  if (probe != nullptr) {
    Actuator a;
    a.name = "probe";
    a.drive_rms_v = amplitude * rig.output_full_scale_v / std::sqrt(2.0);
    Coil c;
    c.frequency_hz = probe->frequency_hz;
    c.output_channel = probe->output;
    c.current_channel = probe->shunt_input;
    a.coils.push_back(c);
    r.actuators.push_back(a);
  }
  return r;
}

double coil_amplitude(const Rig& rig, int coil) {
  const Actuator& a = rig.actuators.at(static_cast<std::size_t>(coil / 3));
  return std::sqrt(2.0) * a.drive_rms_v / rig.output_full_scale_v;
}

void check_options(const CheckWiringOptions& o) {
  if (!(o.tone_s >= 0.1 && o.tone_s <= 10.0))
    throw Error("tone duration " + std::to_string(o.tone_s) + " s: must be 0.1 to 10 s");
  if (!(o.level_dbfs >= -80.0 && o.level_dbfs <= 0.0))
    throw Error("tone level " + std::to_string(o.level_dbfs) + " dBFS: must be -80 to 0 dBFS");
  if (!(o.lead_s >= 0.0 && o.lead_s <= 5.0))
    throw Error("lead " + std::to_string(o.lead_s) + " s: must be 0 to 5 s");
  if (o.thresholds.window_s > o.tone_s)
    throw Error("the analysis window is longer than the tone");
}

CheckWiringResult run_sim(const CheckWiringOptions& o, const JobContext& job) {
  SimDeviceOptions d;
  d.simulation = simulation_config(o.source.simulation);
  d.real_time = false;
  SimDevice device(d);
  CheckWiringResult r;
  r.device = "sim";
  r.rig_path = o.source.rig_path;
  r.rig = o.source.rig_path.empty() ? device.rig() : read_rig_file(o.source.rig_path);
  if (r.rig.sample_rate_hz != device.rig().sample_rate_hz)
    throw Error(o.source.rig_path + ": sample_rate_hz " + std::to_string(r.rig.sample_rate_hz) +
                ", the simulated rig runs at " + std::to_string(device.rig().sample_rate_hz));
  r.info = device.info();
  require_rig_channels(r.rig, r.info);
  r.plan = wiring::wiring_plan(r.rig, r.info.input_channels);
  const Rig& sim_rig = device.rig();
  const int sim_coils = sim_rig.coil_count();
  const double fs = sim_rig.sample_rate_hz;
  // The block rendered before a switch, then 50 ms for the coil currents to settle.
  const std::int64_t skip = d.block_frames + std::llround(0.05 * fs);
  const std::int64_t frames = std::llround(o.tone_s * fs);

  CaptureSink sink;
  device.open(sim_rig, sink);
  for (int c = 0; c < sim_coils; ++c) device.set_coil_current_scale(c, 0.0);
  device.start();
  struct Closer {
    CaptureSink& s;
    SimDevice& d;
    ~Closer() {
      s.close();
      d.stop();
    }
  } closer{sink, device};

  const int steps = static_cast<int>(r.plan.outputs.size()) + 1;
  wiring::Capture silence = reserve(r.info.input_channels, frames);
  sink.arm(silence, skip);
  wait_full(sink, r.device, "noise floor", 60.0);
  job.progress(1.0 / steps);
  std::vector<wiring::Capture> tones;
  for (std::size_t k = 0; k < r.plan.outputs.size(); ++k) {
    if (job.stop_requested()) {
      r.cancelled = true;
      return r;
    }
    const int out = r.plan.outputs[k].output;
    double drive = 0.0;
    for (int c = 0; c < sim_coils; ++c) {
      const bool on = sim_rig.actuators[static_cast<std::size_t>(c / 3)]
                          .coils[static_cast<std::size_t>(c % 3)]
                          .output_channel == out;
      device.set_coil_current_scale(c, on ? 1.0 : 0.0);
      if (on) drive = coil_amplitude(sim_rig, c);
    }
    r.tone_dbfs.push_back(drive > 0.0 ? 20.0 * std::log10(drive) : -INFINITY);
    tones.push_back(reserve(r.info.input_channels, frames));
    sink.arm(tones.back(), skip);
    wait_full(sink, r.device, "tone on output " + std::to_string(out), 60.0);
    job.progress(static_cast<double>(k + 2) / steps);
  }
  wiring::Thresholds t = o.thresholds;
  t.judge_sensors = !o.coils_only;
  r.report = wiring::analyse_wiring(r.plan, silence, tones, t);
  return r;
}

CheckWiringResult run_portaudio(const CheckWiringOptions& o, const JobContext& job) {
  if (o.source.rig_path.empty())
    throw Error("--device " + o.source.spec() +
                ": an audio interface needs --rig (which channel is which coil and element)");
  PortAudioOptions p;
  p.host_api = o.source.host_api;
  p.device_name = o.source.device_name;
  p.suggested_latency_s = o.source.latency_s;
  // Through the backend: the command line loads PortAudio only here (decision 0033).
  const std::unique_ptr<Device> device = make_portaudio_device(p);
  CheckWiringResult r;
  r.rig_path = o.source.rig_path;
  r.rig = read_rig_file(o.source.rig_path);
  const double fs = r.rig.sample_rate_hz;
  const double level = std::pow(10.0, o.level_dbfs / 20.0);
  const std::int64_t frames = std::llround((o.lead_s + o.tone_s) * fs);
  // The first input block can take seconds on PulseAudio (PortAudioOptions::start_timeout_s).
  const double timeout_s = p.start_timeout_s + o.lead_s + o.tone_s + 2.0;
  CaptureSink sink;
  const int steps = r.rig.coil_count() + 1;

  auto record = [&](const Rig& probe, wiring::Capture& into, const std::string& step) {
    device->open(probe, sink);
    into = reserve(device->info().input_channels, frames);
    sink.arm(into, 0);
    device->start();
    try {
      wait_full(sink, r.device.empty() ? device->info().name : r.device, step, timeout_s);
    } catch (...) {
      device->stop();
      throw;
    }
    device->stop();
  };

  wiring::Capture silence;
  record(probe_rig(r.rig, nullptr, 0.0), silence, "noise floor");
  r.info = device->info();
  r.device = r.info.name;
  require_rig_channels(r.rig, r.info);
  r.plan = wiring::wiring_plan(r.rig, r.info.input_channels);
  job.progress(1.0 / steps);
  std::vector<wiring::Capture> tones(r.plan.outputs.size());
  for (std::size_t k = 0; k < r.plan.outputs.size(); ++k) {
    if (job.stop_requested()) {
      r.cancelled = true;
      return r;
    }
    const wiring::ProbedOutput& probe = r.plan.outputs[k];
    const double amplitude = std::min(level, coil_amplitude(r.rig, probe.coil));
    r.tone_dbfs.push_back(20.0 * std::log10(amplitude));
    record(probe_rig(r.rig, &probe, amplitude), tones[k],
           "tone on output " + std::to_string(probe.output));
    job.progress(static_cast<double>(k + 2) / steps);
  }
  wiring::Thresholds t = o.thresholds;
  t.judge_sensors = !o.coils_only;
  r.report = wiring::analyse_wiring(r.plan, silence, tones, t);
  return r;
}

nlohmann::json db(double v) {
  return std::isfinite(v) ? nlohmann::json(std::round(v * 100.0) / 100.0) : nlohmann::json();
}

const char* role_name(wiring::InputRole role) {
  switch (role) {
    case wiring::InputRole::kShunt:
      return "shunt";
    case wiring::InputRole::kSensor:
      return "sensor";
    case wiring::InputRole::kUnused:
      return "unused";
  }
  return "?";
}

}  // namespace

CheckWiringResult check_wiring(const CheckWiringOptions& o, const JobContext& job) {
  check_options(o);
  switch (o.source.kind) {
    case SourceKind::kSimulated:
      if (!o.source.host_api.empty())
        throw Error("--device sim: --host-api applies to an audio interface");
      return run_sim(o, job);
    case SourceKind::kAudioInterface:
      return run_portaudio(o, job);
    case SourceKind::kReplay:
      break;
  }
  throw Error("--device " + o.source.spec() +
              ": the wiring check plays tones, so it needs the simulated rig or an audio "
              "interface, not a replay");
}

std::string wiring_report_json(const CheckWiringResult& r) {
  using nlohmann::json;
  const wiring::WiringReport& rep = r.report;
  json doc;
  doc["format"] = "metrack-wiring-report/1";
  doc["device"] = r.device;
  doc["rig"] = r.rig_path;
  doc["input_channels"] = r.info.input_channels;
  doc["output_channels"] = r.info.output_channels;
  doc["sample_rate_hz"] = r.rig.sample_rate_hz;
  doc["agrees"] = r.agrees();
  doc["cancelled"] = r.cancelled;
  doc["thresholds"] = {{"heard_above_floor_db", rep.thresholds.heard_above_floor_db},
                       {"heard_min_dbfs", rep.thresholds.heard_min_dbfs},
                       {"crosstalk_limit_db", rep.thresholds.crosstalk_limit_db},
                       {"window_s", rep.thresholds.window_s},
                       {"judge_sensors", rep.thresholds.judge_sensors}};
  json outputs = json::array();
  for (std::size_t k = 0; k < rep.outputs.size(); ++k) {
    const wiring::OutputResult& o = rep.outputs[k];
    json levels = json::array(), floors = json::array();
    for (std::size_t i = 0; i < o.level_dbfs.size(); ++i) {
      levels.push_back(db(o.level_dbfs[i]));
      floors.push_back(db(o.floor_dbfs[i]));
    }
    outputs.push_back({{"output", o.probe.output},
                       {"coil", o.probe.coil_name},
                       {"frequency_hz", o.probe.frequency_hz},
                       {"shunt_input", o.probe.shunt_input},
                       {"tone_dbfs", k < r.tone_dbfs.size() ? db(r.tone_dbfs[k]) : json()},
                       {"verdict", wiring::to_string(o.verdict)},
                       {"agrees", o.agrees()},
                       {"heard_on", o.heard},
                       {"strong_crosstalk_on", o.strong_crosstalk},
                       {"level_dbfs", levels},
                       {"floor_dbfs", floors},
                       {"text", rep.output_line(k)}});
  }
  doc["outputs"] = outputs;
  json inputs = json::array();
  for (std::size_t i = 0; i < rep.inputs.size(); ++i) {
    const wiring::InputResult& in = rep.inputs[i];
    json heard = json::array();
    for (int k : in.heard) heard.push_back(rep.outputs[static_cast<std::size_t>(k)].probe.output);
    inputs.push_back({{"input", in.input.input},
                      {"role", role_name(in.input.role)},
                      {"name", in.input.name},
                      {"verdict", wiring::to_string(in.verdict)},
                      {"agrees", in.agrees()},
                      {"judged", in.judged},
                      {"hears_outputs", heard},
                      {"peak_dbfs", db(in.peak_abs > 0.0 ? 20.0 * std::log10(in.peak_abs) : -INFINITY)},
                      {"floor_min_dbfs", db(in.floor_min_dbfs)},
                      {"floor_max_dbfs", db(in.floor_max_dbfs)},
                      {"text", rep.input_line(i)}});
  }
  doc["inputs"] = inputs;
  json swaps = json::array();
  for (const wiring::Swap& s : rep.swaps)
    swaps.push_back({{"outputs", {rep.outputs[static_cast<std::size_t>(s.output_a)].probe.output,
                                  rep.outputs[static_cast<std::size_t>(s.output_b)].probe.output}},
                     {"coils", {rep.outputs[static_cast<std::size_t>(s.output_a)].probe.coil_name,
                                rep.outputs[static_cast<std::size_t>(s.output_b)].probe.coil_name}},
                     {"text", rep.swap_line(s)}});
  doc["swaps"] = swaps;
  doc["lines"] = r.cancelled ? json::array() : json(rep.lines());
  return doc.dump(2) + "\n";
}

std::vector<std::string> silent_channels_in_report(const std::string& path) {
  const std::string text = read_text_input(path, "wiring report", 64u << 20);
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not JSON: " + json_library_words(e.what()));
  }
  if (!doc.is_object() || !doc.contains("format") || !doc["format"].is_string() ||
      doc["format"].get<std::string>() != "metrack-wiring-report/1")
    throw Error(path + ": format: not a metrack wiring report (metrack check-wiring --out)");
  if (!doc.contains("inputs") || !doc["inputs"].is_array())
    throw Error(path + ": inputs: missing or not a list");
  std::vector<std::string> out;
  for (std::size_t i = 0; i < doc["inputs"].size(); ++i) {
    const auto& in = doc["inputs"][i];
    if (!in.is_object() || !in.contains("verdict") || !in["verdict"].is_string() ||
        !in.contains("text") || !in["text"].is_string())
      throw Error(path + ": inputs[" + std::to_string(i) + "]: needs verdict and text");
    const std::string v = in["verdict"].get<std::string>();
    if (v == wiring::to_string(wiring::InputVerdict::kDigitalZero) ||
        v == wiring::to_string(wiring::InputVerdict::kNoiseOnly))
      out.push_back(in["text"].get<std::string>());
  }
  return out;
}

}  // namespace metrack::io
