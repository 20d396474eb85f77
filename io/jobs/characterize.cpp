#include "io/jobs/characterize.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/dsp/sensor_model.h"
#include "core/error.h"
#include "core/sim/characterization_sim.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "io/audio_file.h"
#include "io/rig_json.h"

namespace metrack::io {

std::pair<int, int> find_element(const Rig& rig, const std::string& name, const std::string& rig_path) {
  const auto dash = name.find('-');
  if (dash != std::string::npos && dash + 2 == name.size()) {
    const std::string sensor = name.substr(0, dash);
    const char axis = static_cast<char>(std::tolower(static_cast<unsigned char>(name[dash + 1])));
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      if (rig.sensors[s].name == sensor)
        for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i)
          if (rig.sensors[s].elements[i].axis == axis) return {static_cast<int>(s), static_cast<int>(i)};
  }
  throw Error("element \"" + name + "\": not in " + rig_path +
              " (name it as sensor-axis, e.g. S0-X)");
}

CharacterizationSimResult simulate_characterization(const CharacterizationSimOptions& o,
                                                    const Progress& progress) {
  if (o.out_dir.empty()) throw Error("--out: no output directory given");
  if (!(o.duration_s > 0.0)) throw Error("--duration must be positive");
  const Rig table = sim::default_rig();
  const auto [s, i] = find_element(table, o.element, "Table A1 (S0-X ... S3-Z)");
  const Element& e = table.sensors[s].elements[i];
  sim::CharacterizationScenario sc;
  sc.element = {o.center_frequency_hz.value_or(e.center_frequency_hz),
                o.bandwidth_hz.value_or(e.bandwidth_hz), o.gain_db.value_or(e.gain_db),
                table.sample_rate_hz};
  sc.sensitivity_v_per_t = o.sensitivity_v_per_t.value_or(e.sensitivity_v_per_t);
  sc.seed = o.seed;
  sim::CharacterizationSim simulator(sc);

  std::filesystem::create_directories(o.out_dir);
  CharacterizationSimResult r;
  r.audio_path = (std::filesystem::path(o.out_dir) / "characterization.wav").string();
  r.truth_path = (std::filesystem::path(o.out_dir) / "truth.json").string();
  r.reference_sensitivity_v_per_t = sc.reference_sensitivity_v_per_t;
  AudioWriter audio(r.audio_path, sim::CharacterizationSim::kChannels, sc.sample_rate_hz);
  const auto total = static_cast<std::size_t>(std::llround(o.duration_s * sc.sample_rate_hz));
  std::vector<float> block(2 * 4800);
  for (std::size_t done = 0; done < total;) {
    const std::size_t n = std::min<std::size_t>(4800, total - done);
    simulator.render(block.data(), n);
    audio.write(block.data(), static_cast<SampleIndex>(n));
    done += n;
    if (!keep_going(progress, static_cast<double>(done) / total)) break;
  }
  audio.close();

  const auto& t = simulator.truth();
  nlohmann::json truth = {
      {"format", "metrack-characterization-truth/1"},
      {"element", o.element},
      {"physical", {{"center_frequency_hz", t.response.center_frequency_hz},
                    {"bandwidth_hz", t.response.bandwidth_hz},
                    {"gain_db", t.response.gain_db},
                    {"sensitivity_v_per_t", t.sensitivity_v_per_t}}},
      {"peak_frequency_hz", t.peak_frequency_hz},
      {"peak_sensitivity_v_per_t", t.peak_sensitivity_v_per_t},
      {"reference_sensitivity_v_per_t", t.reference_sensitivity_v_per_t},
      {"field_rms_t", t.field_rms_t},
      {"sensor_channel", 0},
      {"reference_channel", 1}};
  std::ofstream(r.truth_path) << truth.dump(2) << "\n";
  return r;
}

CharacterizeReport run_characterize(const CharacterizeOptions& o, const Progress& progress) {
  if (!(o.reference_sensitivity_v_per_t > 0.0))
  {
    char v[64];
    std::snprintf(v, sizeof v, "%g", o.reference_sensitivity_v_per_t);
    throw Error(std::string("--reference-sensitivity ") + v + ": must be a positive number of V/T");
  }
  if (o.update && (o.rig_path.empty() || o.element.empty()))
    throw Error("--update needs --rig and --element");
  CharacterizeReport report;
  report.element = o.element;
  std::optional<Rig> rig;
  if (!o.rig_path.empty()) {
    rig = read_rig_file(o.rig_path);
    if (!o.element.empty()) find_element(*rig, o.element, o.rig_path);  // fail early
    for (const auto& a : rig->actuators)
      for (const auto& c : a.coils) report.carriers_hz.push_back(c.frequency_hz);
  }
  characterization::CharacterizerConfig config;
  if (!report.carriers_hz.empty()) config.carriers_hz = report.carriers_hz;
  report.carriers_hz = config.carriers_hz;
  config.reference_sensitivity_v_per_t = o.reference_sensitivity_v_per_t;
  config.sensor_full_scale_v = o.sensor_full_scale_v;
  config.reference_full_scale_v = o.reference_full_scale_v;

  AudioReader audio(o.audio_path);
  const int ch = audio.info().channels;
  for (int c : {o.sensor_channel, o.reference_channel})
    if (c < 0 || c >= ch)
      throw Error(o.audio_path + ": has " + std::to_string(ch) + " channels, channel " +
                  std::to_string(c) + " was asked for");
  if (o.sensor_channel == o.reference_channel)
    throw Error("--sensor-channel and --reference-channel are both " + std::to_string(o.sensor_channel));
  config.welch.sample_rate_hz = audio.info().sample_rate_hz;
  characterization::Characterizer characterizer(config);
  std::vector<float> block(static_cast<std::size_t>(ch) * 4800);
  const double total = std::max<double>(1.0, static_cast<double>(audio.info().frames));
  SampleIndex done = 0;
  while (const SampleIndex n = audio.read(block.data(), 4800)) {
    characterizer.push_interleaved(block.data(), static_cast<std::size_t>(n), ch, o.sensor_channel,
                                   o.reference_channel);
    done += n;
    if (!keep_going(progress, done / total)) throw Error("characterization cancelled");
  }
  report.result = characterizer.finish();

  if (!o.out_path.empty()) {
    std::ofstream out(o.out_path);
    if (!out) throw Error(o.out_path + ": cannot write");
    out << characterization_to_json(report).dump(2) << "\n";
  }
  if (o.update) {
    const auto [s, i] = find_element(*rig, o.element, o.rig_path);
    Element& e = rig->sensors[s].elements[i];
    const auto& fit = report.result.fit;
    e.center_frequency_hz = std::round(fit.response.center_frequency_hz * 1000.0) / 1000.0;
    e.bandwidth_hz = std::round(fit.response.bandwidth_hz * 1000.0) / 1000.0;
    e.gain_db = std::round(fit.response.gain_db * 1000.0) / 1000.0;
    e.sensitivity_v_per_t = std::round(fit.sensitivity_v_per_t);
    e.carrier_phase_rad = fit.carrier_phase_rad;
    write_rig_file(o.rig_path, *rig);
  }
  return report;
}

nlohmann::json characterization_to_json(const CharacterizeReport& r) {
  const auto& fit = r.result.fit;
  nlohmann::json phases = nlohmann::json::array(), residual = nlohmann::json::array();
  for (double p : fit.carrier_phase_rad) phases.push_back(rad_to_deg(p));
  for (double d : fit.carrier_residual_db) residual.push_back(d);
  return {{"format", kCharacterizationFormat},
          {"element", r.element},
          {"center_frequency_hz", fit.response.center_frequency_hz},
          {"bandwidth_hz", fit.response.bandwidth_hz},
          {"gain_db", fit.response.gain_db},
          {"sensitivity_v_per_t", fit.sensitivity_v_per_t},
          {"carriers_hz", r.carriers_hz},
          {"carrier_phase_deg", phases},
          {"carrier_residual_db", residual},
          {"fit",
           {{"bandpass_error_db", fit.bandpass.error_db},
            {"sweep_error_db", fit.sweep.error_db},
            {"refined_error_db", fit.refined.error_db},
            {"max_abs_error_db", fit.max_abs_error_db},
            {"mean_coherence", fit.mean_coherence},
            {"segments", fit.segments},
            {"bandpass", {{"center_frequency_hz", fit.bandpass.response.center_frequency_hz},
                          {"bandwidth_hz", fit.bandpass.response.bandwidth_hz},
                          {"gain_db", fit.bandpass.response.gain_db}}},
            {"sweep", {{"center_frequency_hz", fit.sweep.response.center_frequency_hz},
                       {"bandwidth_hz", fit.sweep.response.bandwidth_hz},
                       {"gain_db", fit.sweep.response.gain_db}}}}},
          {"warnings", fit.warnings}};
}

std::string format_characterization(const CharacterizeReport& r) {
  const auto& fit = r.result.fit;
  std::string out;
  char line[200];
  std::snprintf(line, sizeof line, "element %s: %.1f s of sweep, %zu Welch segments, coherence %.4f\n",
                r.element.empty() ? "(unnamed)" : r.element.c_str(),
                static_cast<double>(r.result.frames) / r.result.transfer.sample_rate_hz, fit.segments,
                fit.mean_coherence);
  out += line;
  std::snprintf(line, sizeof line, "%-10s %12s %10s %9s %12s\n", "stage", "fc_hz", "fb_hz", "G_db",
                "error_db");
  out += line;
  for (const auto* st : {&fit.bandpass, &fit.sweep, &fit.refined}) {
    const char* name = st == &fit.bandpass ? "band-pass" : st == &fit.sweep ? "sweep" : "refined";
    std::snprintf(line, sizeof line, "%-10s %12.2f %10.2f %9.2f %12.3f\n", name,
                  st->response.center_frequency_hz, st->response.bandwidth_hz, st->response.gain_db,
                  st->error_db);
    out += line;
  }
  std::snprintf(line, sizeof line, "sensitivity %.1f kV/T (peak)\n", fit.sensitivity_v_per_t / 1e3);
  out += line;
  out += "carrier_hz  phase_deg  equalized_db\n";
  for (std::size_t k = 0; k < fit.carrier_hz.size(); ++k) {
    std::snprintf(line, sizeof line, "%10.1f %10.2f %13.2f\n", fit.carrier_hz[k],
                  rad_to_deg(fit.carrier_phase_rad[k]), fit.carrier_residual_db[k]);
    out += line;
  }
  for (const auto& w : fit.warnings) out += "warning: " + w + "\n";
  return out;
}

}  // namespace metrack::io
