#include "core/wiring/wiring_check.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "core/error.h"
#include "core/wiring/tone_level.h"

namespace metrack::wiring {

namespace {

std::string db_text(double db) {
  if (!std::isfinite(db)) return db < 0 ? "-inf" : "inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.1f", db);
  return b;
}

std::string hz_text(double hz) {
  char b[32];
  std::snprintf(b, sizeof b, "%g", hz);
  return b;
}

}  // namespace

std::string RigInput::label() const {
  switch (role) {
    case InputRole::kShunt:
      return "shunt of " + name;
    case InputRole::kSensor:
      return name;
    case InputRole::kUnused:
      return "not in the rig";
  }
  return "?";
}

const char* to_string(OutputVerdict v) {
  switch (v) {
    case OutputVerdict::kAsTheRigSays:
      return "as the rig says";
    case OutputVerdict::kHeardElsewhere:
      return "heard elsewhere";
    case OutputVerdict::kHeardNowhere:
      return "heard nowhere";
  }
  return "?";
}

const char* to_string(InputVerdict v) {
  switch (v) {
    case InputVerdict::kOk:
      return "ok";
    case InputVerdict::kDigitalZero:
      return "silent (digital zero)";
    case InputVerdict::kNoiseOnly:
      return "noise only";
    case InputVerdict::kWrongOutput:
      return "hears another coil";
    case InputVerdict::kUnusedHears:
      return "not in the rig, hears a coil";
  }
  return "?";
}

WiringPlan wiring_plan(const Rig& rig, int input_channels) {
  WiringPlan plan;
  plan.sample_rate_hz = rig.sample_rate_hz;
  plan.inputs.resize(static_cast<std::size_t>(std::max(0, input_channels)));
  for (int i = 0; i < input_channels; ++i) plan.inputs[static_cast<std::size_t>(i)].input = i;
  auto claim = [&](int channel, const std::string& path, InputRole role, int coil,
                   const std::string& name) {
    if (channel < 0 || channel >= input_channels)
      throw Error(path + " = " + std::to_string(channel) + ": the device has " +
                  std::to_string(input_channels) + " input channels");
    RigInput& in = plan.inputs[static_cast<std::size_t>(channel)];
    in.role = role;
    in.coil = coil;
    in.name = name;
  };
  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const Actuator& act = rig.actuators[a];
    for (std::size_t j = 0; j < act.coils.size(); ++j) {
      const Coil& c = act.coils[j];
      ProbedOutput p;
      p.output = c.output_channel;
      p.coil = static_cast<int>(plan.outputs.size());
      p.coil_name = act.name + "." + std::string(1, c.axis);
      p.frequency_hz = c.frequency_hz;
      p.shunt_input = c.current_channel;
      claim(c.current_channel,
            "actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) +
                "].current_channel",
            InputRole::kShunt, p.coil, p.coil_name);
      plan.outputs.push_back(p);
    }
  }
  for (std::size_t s = 0; s < rig.sensors.size(); ++s)
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i) {
      const Element& e = rig.sensors[s].elements[i];
      claim(e.input_channel,
            "sensors[" + std::to_string(s) + "].elements[" + std::to_string(i) + "].input_channel",
            InputRole::kSensor, -1, rig.sensors[s].name + "." + std::string(1, e.axis));
    }
  return plan;
}

WiringReport analyse_wiring(const WiringPlan& plan, const Capture& silence,
                            const std::vector<Capture>& tones, const Thresholds& t) {
  const int channels = static_cast<int>(plan.inputs.size());
  auto check = [&](const Capture& c, const std::string& what) {
    if (c.channels != channels ||
        c.samples.size() != static_cast<std::size_t>(c.frames) * static_cast<std::size_t>(channels))
      throw Error("wiring check: the " + what + " recording has " + std::to_string(c.channels) +
                  " channels and " + std::to_string(c.samples.size()) +
                  " samples, the plan has " + std::to_string(channels) + " inputs");
  };
  check(silence, "silent");
  if (tones.size() != plan.outputs.size())
    throw Error("wiring check: " + std::to_string(tones.size()) + " tone recordings for " +
                std::to_string(plan.outputs.size()) + " outputs");
  for (std::size_t k = 0; k < tones.size(); ++k)
    check(tones[k], "output " + std::to_string(plan.outputs[k].output));

  const int window = std::max(1, static_cast<int>(std::lround(t.window_s * plan.sample_rate_hz)));
  auto level = [&](const Capture& c, int input, double f) {
    return to_dbfs(tone_amplitude(c.samples.data(), c.channels, input, c.frames, f,
                                  plan.sample_rate_hz, window));
  };
  auto sensor = [&](int i) {
    return plan.inputs[static_cast<std::size_t>(i)].role == InputRole::kSensor;
  };

  WiringReport r;
  r.thresholds = t;
  for (std::size_t k = 0; k < plan.outputs.size(); ++k) {
    OutputResult o;
    o.probe = plan.outputs[k];
    const double f = o.probe.frequency_hz;
    for (int i = 0; i < channels; ++i) {
      o.level_dbfs.push_back(level(tones[k], i, f));
      o.floor_dbfs.push_back(level(silence, i, f));
      const double L = o.level_dbfs.back(), F = o.floor_dbfs.back();
      if (L >= t.heard_min_dbfs && L - F >= t.heard_above_floor_db) o.heard.push_back(i);
    }
    std::stable_sort(o.heard.begin(), o.heard.end(), [&](int a, int b) {
      return o.level_dbfs[static_cast<std::size_t>(a)] > o.level_dbfs[static_cast<std::size_t>(b)];
    });
    for (int i : o.heard)
      if (!sensor(i)) {
        o.loudest_wired_input = i;
        break;
      }
    if (o.heard.empty())
      o.verdict = OutputVerdict::kHeardNowhere;
    else if (o.loudest_wired_input == o.probe.shunt_input)
      o.verdict = OutputVerdict::kAsTheRigSays;
    else
      o.verdict = OutputVerdict::kHeardElsewhere;
    if (o.verdict == OutputVerdict::kAsTheRigSays) {
      const double own = o.level_dbfs[static_cast<std::size_t>(o.probe.shunt_input)];
      for (int i : o.heard)
        if (i != o.probe.shunt_input && !sensor(i) &&
            o.level_dbfs[static_cast<std::size_t>(i)] - own >= t.crosstalk_limit_db)
          o.strong_crosstalk.push_back(i);
    }
    r.outputs.push_back(std::move(o));
  }

  for (int i = 0; i < channels; ++i) {
    InputResult in;
    in.input = plan.inputs[static_cast<std::size_t>(i)];
    in.peak_abs = peak_abs(silence.samples.data(), channels, i, silence.frames);
    for (const Capture& c : tones)
      in.peak_abs = std::max(in.peak_abs, peak_abs(c.samples.data(), channels, i, c.frames));
    in.floor_min_dbfs = std::numeric_limits<double>::infinity();
    in.floor_max_dbfs = -std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < r.outputs.size(); ++k) {
      const OutputResult& o = r.outputs[k];
      const double F = o.floor_dbfs[static_cast<std::size_t>(i)];
      in.floor_min_dbfs = std::min(in.floor_min_dbfs, F);
      in.floor_max_dbfs = std::max(in.floor_max_dbfs, F);
      if (std::find(o.heard.begin(), o.heard.end(), i) != o.heard.end())
        in.heard.push_back(static_cast<int>(k));
    }
    std::stable_sort(in.heard.begin(), in.heard.end(), [&](int a, int b) {
      return r.outputs[static_cast<std::size_t>(a)].level_dbfs[static_cast<std::size_t>(i)] >
             r.outputs[static_cast<std::size_t>(b)].level_dbfs[static_cast<std::size_t>(i)];
    });
    const InputRole role = in.input.role;
    in.judged = role != InputRole::kSensor || t.judge_sensors;
    if (in.heard.empty()) {
      if (role == InputRole::kUnused)
        in.verdict = InputVerdict::kOk;
      else
        in.verdict = in.peak_abs == 0.0 ? InputVerdict::kDigitalZero : InputVerdict::kNoiseOnly;
    } else if (role == InputRole::kShunt) {
      in.verdict = r.outputs[static_cast<std::size_t>(in.heard.front())].probe.coil == in.input.coil
                       ? InputVerdict::kOk
                       : InputVerdict::kWrongOutput;
    } else if (role == InputRole::kUnused) {
      in.verdict = InputVerdict::kUnusedHears;
    }
    r.inputs.push_back(std::move(in));
  }

  // A swap: a's loudest wired input is b's shunt and b's is a's.
  for (std::size_t a = 0; a < r.outputs.size(); ++a)
    for (std::size_t b = a + 1; b < r.outputs.size(); ++b) {
      const OutputResult& oa = r.outputs[a];
      const OutputResult& ob = r.outputs[b];
      if (oa.verdict == OutputVerdict::kHeardElsewhere &&
          ob.verdict == OutputVerdict::kHeardElsewhere &&
          oa.loudest_wired_input == ob.probe.shunt_input &&
          ob.loudest_wired_input == oa.probe.shunt_input)
        r.swaps.push_back({static_cast<int>(a), static_cast<int>(b)});
    }
  return r;
}

bool WiringReport::agrees() const {
  return std::all_of(outputs.begin(), outputs.end(), [](const auto& o) { return o.agrees(); }) &&
         std::all_of(inputs.begin(), inputs.end(), [](const auto& i) { return i.agrees(); });
}

std::string WiringReport::output_line(std::size_t k) const {
  const OutputResult& o = outputs.at(k);
  const ProbedOutput& p = o.probe;
  auto L = [&](int i) { return o.level_dbfs[static_cast<std::size_t>(i)]; };
  auto role = [&](int i) { return inputs[static_cast<std::size_t>(i)].input.role; };
  auto label = [&](int i) { return inputs[static_cast<std::size_t>(i)].input.label(); };
  std::string s = "coil " + p.coil_name + " (output " + std::to_string(p.output) + ", " +
                  hz_text(p.frequency_hz) + " Hz): ";
  if (o.verdict == OutputVerdict::kHeardNowhere)
    return s + "heard nowhere (its shunt, input " + std::to_string(p.shunt_input) + ", at " +
           db_text(L(p.shunt_input)) + " dBFS, floor " +
           db_text(o.floor_dbfs[static_cast<std::size_t>(p.shunt_input)]) + " dBFS)";
  // The reference level the others are given relative to: its shunt where it is heard there,
  // else the loudest input that heard it.
  const bool on_shunt =
      std::find(o.heard.begin(), o.heard.end(), p.shunt_input) != o.heard.end();
  const int ref = on_shunt ? p.shunt_input
                           : (o.loudest_wired_input >= 0 ? o.loudest_wired_input : o.heard.front());
  if (o.verdict == OutputVerdict::kAsTheRigSays) {
    s += "heard on input " + std::to_string(p.shunt_input) + " (its shunt, as the rig says) at " +
         db_text(L(ref)) + " dBFS";
  } else if (on_shunt) {
    s += "heard louder on input " + std::to_string(ref) + " (" + label(ref) + ") at " +
         db_text(L(ref)) + " dBFS than on its shunt, input " + std::to_string(p.shunt_input) +
         " (" + db_text(L(p.shunt_input) - L(ref)) + " dB)";
  } else {
    s += "not heard on its shunt, input " + std::to_string(p.shunt_input) + "; heard on input " +
         std::to_string(ref) + " (" + label(ref) + ") at " + db_text(L(ref)) + " dBFS";
  }
  std::vector<std::string> also;
  int sensors = 0, loudest_sensor = -1;
  for (int i : o.heard) {
    if (i == ref || i == p.shunt_input) continue;
    if (role(i) == InputRole::kSensor) {
      if (sensors++ == 0) loudest_sensor = i;
      continue;
    }
    const bool strong = std::find(o.strong_crosstalk.begin(), o.strong_crosstalk.end(), i) !=
                        o.strong_crosstalk.end();
    also.push_back("input " + std::to_string(i) + " (" + label(i) + ": " +
                   (strong ? "strong crosstalk " : "crosstalk ") + db_text(L(i) - L(ref)) +
                   " dB)");
  }
  if (sensors == 1)
    also.push_back("input " + std::to_string(loudest_sensor) + " (" + label(loudest_sensor) +
                   ": " + db_text(L(loudest_sensor) - L(ref)) + " dB)");
  else if (sensors > 1)
    also.push_back(std::to_string(sensors) + " sensor elements (loudest input " +
                   std::to_string(loudest_sensor) + ", " + label(loudest_sensor) + ": " +
                   db_text(L(loudest_sensor) - L(ref)) + " dB)");
  for (std::size_t n = 0; n < also.size(); ++n) s += (n == 0 ? " and on " : ", ") + also[n];
  return s;
}

std::string WiringReport::input_line(std::size_t i) const {
  const InputResult& in = inputs.at(i);
  std::string s = "input " + std::to_string(in.input.input) + " (" + in.input.label() + "): ";
  auto out_name = [&](int k) {
    const ProbedOutput& p = outputs[static_cast<std::size_t>(k)].probe;
    return "output " + std::to_string(p.output) + " (" + p.coil_name + ")";
  };
  auto level = [&](int k) {
    return outputs[static_cast<std::size_t>(k)].level_dbfs[static_cast<std::size_t>(i)];
  };
  switch (in.verdict) {
    case InputVerdict::kDigitalZero:
      return s + "silent (digital zero: every sample exactly 0)";
    case InputVerdict::kNoiseOnly:
      return s + "noise only (floor " + db_text(in.floor_min_dbfs) + " to " +
             db_text(in.floor_max_dbfs) + " dBFS at the carriers; peak " +
             db_text(to_dbfs(in.peak_abs)) + " dBFS; no coil heard)";
    case InputVerdict::kWrongOutput: {
      s += "heard " + out_name(in.heard.front()) + " at " + db_text(level(in.heard.front())) +
           " dBFS, the rig expects ";
      for (std::size_t k = 0; k < outputs.size(); ++k)
        if (outputs[k].probe.coil == in.input.coil) return s + out_name(static_cast<int>(k));
      return s + "coil " + in.input.name;
    }
    case InputVerdict::kUnusedHears:
    case InputVerdict::kOk:
      break;
  }
  if (in.heard.empty()) return s + "hears nothing";
  s += "hears " + out_name(in.heard.front()) + " at " + db_text(level(in.heard.front())) +
       " dBFS";
  if (in.heard.size() > 1)
    s += " and " + std::to_string(in.heard.size() - 1) + " more coil" +
         (in.heard.size() > 2 ? "s" : "");
  return s;
}

std::string WiringReport::swap_line(const Swap& sw) const {
  const ProbedOutput& a = outputs.at(static_cast<std::size_t>(sw.output_a)).probe;
  const ProbedOutput& b = outputs.at(static_cast<std::size_t>(sw.output_b)).probe;
  return "swap: coils " + a.coil_name + " and " + b.coil_name + " are swapped: output " +
         std::to_string(a.output) + " (" + a.coil_name + ") comes back on input " +
         std::to_string(b.shunt_input) + ", " + b.coil_name + "'s shunt, and output " +
         std::to_string(b.output) + " (" + b.coil_name + ") on input " +
         std::to_string(a.shunt_input) + ", " + a.coil_name +
         "'s shunt: two output cables, two shunt cables, or the two coils' channels in the rig "
         "file are crossed";
}

std::vector<std::string> WiringReport::lines() const {
  std::vector<std::string> out;
  for (std::size_t k = 0; k < outputs.size(); ++k) {
    std::string line = output_line(k);
    if (!outputs[k].strong_crosstalk.empty()) line += " - crosstalk too strong";
    out.push_back(std::move(line));
  }
  for (std::size_t i = 0; i < inputs.size(); ++i) {
    const InputResult& in = inputs[i];
    if (in.verdict != InputVerdict::kOk)
      out.push_back(input_line(i) + (in.judged ? "" : " - not judged (coils only)"));
  }
  for (const Swap& s : swaps) out.push_back(swap_line(s));
  int problems = 0;
  for (const auto& o : outputs) problems += o.agrees() ? 0 : 1;
  for (const auto& i : inputs) problems += i.agrees() ? 0 : 1;
  out.push_back(problems == 0 ? "the wiring agrees with the rig"
                              : "the wiring disagrees with the rig: " + std::to_string(problems) +
                                    " finding" + (problems > 1 ? "s" : "") + " above");
  return out;
}

}  // namespace metrack::wiring
