#include "core/rig.h"
#include "core/rig_identity.h"

#include <cmath>
#include <iomanip>
#include <map>
#include <sstream>

#include "core/drive_level.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "core/units.h"

namespace metrack {

double db_to_amplitude(double db) {
  return std::pow(10.0, db / 20.0);
}
double amplitude_to_db(double ratio) {
  return 20.0 * std::log10(ratio);
}

int Rig::coil_count() const {
  int n = 0;
  for (const auto& a : actuators) n += static_cast<int>(a.coils.size());
  return n;
}

int Rig::required_input_channels() const {
  int highest = -1;
  for (const auto& a : actuators)
    for (const auto& c : a.coils) highest = std::max(highest, c.current_channel);
  for (const auto& s : sensors)
    for (const auto& e : s.elements) highest = std::max(highest, e.input_channel);
  return highest + 1;
}

int Rig::required_output_channels() const {
  int highest = -1;
  for (const auto& a : actuators)
    for (const auto& c : a.coils) highest = std::max(highest, c.output_channel);
  return highest + 1;
}

std::string Rig::pair_name(int actuator, int sensor) const {
  return actuators.at(actuator).name + "-" + sensors.at(sensor).name;
}

namespace {

[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw Error(path + ": " + what);
}

void require_positive(const std::string& path, double value) {
  if (!(value > 0.0) || !std::isfinite(value)) {
    std::ostringstream s;
    s << value << ", must be a positive number";
    fail(path, s.str());
  }
}

// A quantity that must be positive (a zero drive level is a coil switched
// off, not a rig) and inside its plausible range.
void require_plausible(const PlausibleRange& r, const std::string& path, double value) {
  check_range(r, value, path);
  if (!(value > 0.0)) require_positive(path, value);
}

std::string idx(const std::string& base, std::size_t i) {
  return base + "[" + std::to_string(i) + "]";
}

}  // namespace

std::vector<std::string> validate_rig(const Rig& rig) {
  std::vector<std::string> warnings;
  require_plausible(range::kSampleRateHz, "sample_rate_hz", rig.sample_rate_hz);
  // Below 16 samples a frame the per-frame work outruns the audio (a 1-sample
  // frame records nothing); above 8192 the estimates come slower than 6 Hz.
  check_range(range::kFrameSize, rig.frame_size, "frame_size");
  if (rig.matched_filter_length <= 0 || rig.matched_filter_length > kMaxMatchedFilterLength)
    fail("matched_filter_length", std::to_string(rig.matched_filter_length) + ", must be 1 to " +
                                      std::to_string(kMaxMatchedFilterLength));
  require_plausible(range::kFullScaleV, "input_full_scale_v", rig.input_full_scale_v);
  require_plausible(range::kFullScaleV, "output_full_scale_v", rig.output_full_scale_v);
  require_plausible(range::kShuntOhm, "shunt_ohm", rig.shunt_ohm);
  if (rig.actuators.empty()) fail("actuators", "the rig has no actuator");
  if (rig.sensors.empty()) fail("sensors", "the rig has no sensor node");

  const double nyquist_hz = rig.sample_rate_hz / 2.0;
  std::map<int, std::string> input_owner;
  std::map<int, std::string> output_owner;
  std::map<double, std::string> carrier_owner;
  std::map<std::string, std::string> name_owner;
  auto claim = [](std::map<int, std::string>& owner, int channel, const std::string& path) {
    if (channel < 0) fail(path, std::to_string(channel) + ", channels are 0-based and >= 0");
    if (channel >= kMaxChannels)
      fail(path, std::to_string(channel) + ", above the " + std::to_string(kMaxChannels) +
                     " channels metrack handles");
    auto [it, inserted] = owner.emplace(channel, path);
    if (!inserted)
      fail(path, "channel " + std::to_string(channel) + " already used by " + it->second);
  };
  auto claim_name = [&](const std::string& name, const std::string& path) {
    if (name.empty()) fail(path, "empty name");
    auto [it, inserted] = name_owner.emplace(name, path);
    if (!inserted) fail(path, "name \"" + name + "\" already used by " + it->second);
  };
  const char axes[3] = {'x', 'y', 'z'};
  const int total_coils = rig.coil_count();

  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const auto& act = rig.actuators[a];
    const std::string ap = idx("actuators", a);
    claim_name(act.name, ap + ".name");
    require_plausible(range::kDriveRmsV, ap + ".drive_rms_v", act.drive_rms_v);
    if (act.coils.size() != 3)
      fail(ap + ".coils", std::to_string(act.coils.size()) + " coils, a triaxial actuator has 3");
    for (std::size_t j = 0; j < act.coils.size(); ++j) {
      const auto& c = act.coils[j];
      const std::string cp = idx(ap + ".coils", j);
      if (c.axis != axes[j])
        fail(cp + ".axis", std::string("\"") + c.axis + "\", expected \"" + axes[j] + "\"");
      require_plausible(range::kCarrierFrequencyHz, cp + ".frequency_hz", c.frequency_hz);
      if (c.frequency_hz >= nyquist_hz)
        fail(cp + ".frequency_hz", std::to_string(c.frequency_hz) + " Hz is above Nyquist");
      require_plausible(range::kCoilMomentPerAmpereM2, cp + ".moment_per_ampere_m2",
                        c.moment_per_ampere_m2);
      claim(output_owner, c.output_channel, cp + ".output_channel");
      claim(input_owner, c.current_channel, cp + ".current_channel");
      auto [it, inserted] = carrier_owner.emplace(c.frequency_hz, cp);
      if (!inserted)
        fail(cp + ".frequency_hz",
             std::to_string(c.frequency_hz) + " Hz, the carrier of " + it->second);
      const double cycles = c.frequency_hz * rig.matched_filter_length / rig.sample_rate_hz;
      if (std::abs(cycles - std::round(cycles)) > 1e-9) {
        std::ostringstream s;
        s << cp << ".frequency_hz: " << c.frequency_hz << " Hz is " << cycles << " cycles in the "
          << rig.matched_filter_length
          << "-sample matched filter, not a whole number: carriers leak into each other";
        warnings.push_back(s.str());
      }
    }
  }
  for (std::size_t s = 0; s < rig.sensors.size(); ++s) {
    const auto& node = rig.sensors[s];
    const std::string sp = idx("sensors", s);
    claim_name(node.name, sp + ".name");
    if (node.elements.size() != 3)
      fail(sp + ".elements",
           std::to_string(node.elements.size()) + " elements, a triaxial sensor has 3");
    for (std::size_t i = 0; i < node.elements.size(); ++i) {
      const auto& e = node.elements[i];
      const std::string ep = idx(sp + ".elements", i);
      if (e.axis != axes[i])
        fail(ep + ".axis", std::string("\"") + e.axis + "\", expected \"" + axes[i] + "\"");
      claim(input_owner, e.input_channel, ep + ".input_channel");
      require_plausible(range::kCenterFrequencyHz, ep + ".center_frequency_hz",
                        e.center_frequency_hz);
      if (e.center_frequency_hz >= nyquist_hz) fail(ep + ".center_frequency_hz", "above Nyquist");
      require_plausible(range::kBandwidthHz, ep + ".bandwidth_hz", e.bandwidth_hz);
      if (e.bandwidth_hz >= nyquist_hz) fail(ep + ".bandwidth_hz", "above Nyquist");
      require_plausible(range::kSensitivityVPerT, ep + ".sensitivity_v_per_t",
                        e.sensitivity_v_per_t);
      check_range(range::kGainDb, e.gain_db, ep + ".gain_db");
      if (e.carrier_phase_rad) {
        if (static_cast<int>(e.carrier_phase_rad->size()) != total_coils)
          fail(ep + ".carrier_phase_deg", std::to_string(e.carrier_phase_rad->size()) +
                                              " values, the rig has " +
                                              std::to_string(total_coils) + " coils");
        for (std::size_t k = 0; k < e.carrier_phase_rad->size(); ++k)
          check_range(range::kPhaseDeg, rad_to_deg((*e.carrier_phase_rad)[k]),
                      idx(ep + ".carrier_phase_deg", k));
      }
    }
  }
  return warnings;
}

}  // namespace metrack

namespace metrack {

namespace {
// Canonical text of a number: 9 significant digits, so that a rig read back
// from its own JSON (17 digits, phases rounded to 1e-9 degrees) hashes alike.
void put(std::string& out, double v) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.9g;", v == 0.0 ? 0.0 : v);  // -0 and 0 alike
  out += buf;
}
void put(std::string& out, const std::string& s) {
  out += std::to_string(s.size()) + ":" + s + ";";
}
}  // namespace

namespace {
std::string fnv1a64(const std::string& text) {
  // FNV-1a, 64 bit: an identity check, not a security measure.
  std::uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : text) {
    h ^= c;
    h *= 0x100000001b3ull;
  }
  char out[32];
  std::snprintf(out, sizeof out, "fnv1a64:%016llx", static_cast<unsigned long long>(h));
  return out;
}

// The canonical text metrack before 0.5 hashed: the hardware fields and, for
// characterized elements, their carrier phases.
std::string fingerprint_text_v1(const Rig& rig, bool with_phases) {
  std::string text = "metrack-rig-hardware/1;";
  put(text, rig.rig_id);
  put(text, rig.sample_rate_hz);
  put(text, static_cast<double>(rig.frame_size));
  put(text, static_cast<double>(rig.matched_filter_length));
  put(text, rig.input_full_scale_v);
  put(text, rig.shunt_ohm);
  for (const auto& a : rig.actuators) {
    put(text, "A" + a.name);
    for (const auto& c : a.coils) {
      put(text, std::string(1, c.axis));
      put(text, c.frequency_hz);
      put(text, static_cast<double>(c.output_channel));
      put(text, static_cast<double>(c.current_channel));
      put(text, c.moment_per_ampere_m2);
    }
  }
  for (const auto& s : rig.sensors) {
    put(text, "S" + s.name);
    for (const auto& e : s.elements) {
      put(text, std::string(1, e.axis));
      put(text, static_cast<double>(e.input_channel));
      put(text, e.center_frequency_hz);
      put(text, e.bandwidth_hz);
      put(text, e.gain_db);
      put(text, e.sensitivity_v_per_t);
      if (with_phases && e.carrier_phase_rad) {
        text += "phases;";
        // Degrees rounded to 1e-6: what rig.json keeps, with margin.
        for (double p : *e.carrier_phase_rad) put(text, std::round(rad_to_deg(p) * 1e6) / 1e6);
      }
    }
  }
  return text;
}

std::string number_text(double v) {
  std::string out;
  put(out, v);
  out.pop_back();  // put's ';'
  return out;
}
}  // namespace

std::vector<RigHardwareField> rig_hardware_fields(const Rig& rig) {
  std::vector<RigHardwareField> f;
  f.push_back({"rig_id", rig.rig_id});
  f.push_back({"sample_rate_hz", number_text(rig.sample_rate_hz)});
  f.push_back({"frame_size", number_text(rig.frame_size)});
  f.push_back({"matched_filter_length", number_text(rig.matched_filter_length)});
  f.push_back({"input_full_scale_v", number_text(rig.input_full_scale_v)});
  f.push_back({"shunt_ohm", number_text(rig.shunt_ohm)});
  for (const auto& a : rig.actuators)
    for (const auto& c : a.coils) {
      const std::string coil = "coil " + a.name + "." + std::string(1, c.axis) + " ";
      f.push_back({coil + "frequency_hz", number_text(c.frequency_hz)});
      f.push_back({coil + "output_channel", number_text(c.output_channel)});
      f.push_back({coil + "current_channel", number_text(c.current_channel)});
      f.push_back({coil + "moment_per_ampere_m2", number_text(c.moment_per_ampere_m2)});
    }
  for (const auto& s : rig.sensors)
    for (const auto& e : s.elements) {
      const std::string element = "element " + s.name + "." + std::string(1, e.axis) + " ";
      f.push_back({element + "input_channel", number_text(e.input_channel)});
      f.push_back({element + "center_frequency_hz", number_text(e.center_frequency_hz)});
      f.push_back({element + "bandwidth_hz", number_text(e.bandwidth_hz)});
      f.push_back({element + "gain_db", number_text(e.gain_db)});
      f.push_back({element + "sensitivity_v_per_t", number_text(e.sensitivity_v_per_t)});
    }
  return f;
}

std::string rig_fingerprint(const Rig& rig) {
  std::string text = "metrack-rig-hardware/2;";
  for (const auto& [name, value] : rig_hardware_fields(rig)) {
    put(text, name);
    put(text, value);
  }
  return fnv1a64(text);
}

bool rig_fingerprint_matches(const std::string& fingerprint, const Rig& rig) {
  if (fingerprint == rig_fingerprint(rig)) return true;
  // Files written before metrack 0.5 hold the first version, which hashed the
  // carrier phases too: accept it for the rig with or without its phases.
  return fingerprint == fnv1a64(fingerprint_text_v1(rig, true)) ||
         fingerprint == fnv1a64(fingerprint_text_v1(rig, false));
}

std::string drive_clipping_problem(const Rig& rig) {
  for (std::size_t a = 0; a < rig.actuators.size(); ++a) {
    const Actuator& act = rig.actuators[a];
    const double peak_v = std::sqrt(2.0) * act.drive_rms_v;
    if (peak_v <= rig.output_full_scale_v) continue;
    std::ostringstream s;
    s << std::setprecision(4) << "actuators[" << a << "].drive_rms_v = " << act.drive_rms_v
      << " V rms (" << act.name << ": coils ";
    for (std::size_t j = 0; j < act.coils.size(); ++j)
      s << (j ? ", " : "") << act.name << "." << act.coils[j].axis;
    s << " on outputs ";
    for (std::size_t j = 0; j < act.coils.size(); ++j)
      s << (j ? ", " : "") << act.coils[j].output_channel;
    s << ") is a " << peak_v << " V peak, above output_full_scale_v = " << rig.output_full_scale_v
      << " V: the output would clip; lower drive_rms_v to at most "
      << rig.output_full_scale_v / std::sqrt(2.0)
      << " V rms or set output_full_scale_v to the interface's full-scale output in volts";
    return s.str();
  }
  return "";
}

}  // namespace metrack
