#include "io/jobs/characterize_job.h"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/dsp/sensor_model.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "core/sim/characterization_sim.h"
#include "core/sim/hardware.h"
#include "core/units.h"
#include "io/audio_file.h"
#include "io/json_reader.h"
#include "io/output_file.h"
#include "io/record/raw_sample_reader.h"
#include "io/rig_json.h"
#include "io/session_h5/characterization_session.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_time.h"
#include "io/version.h"

namespace metrack::io {

std::pair<int, int> find_element(const Rig& rig, const std::string& name,
                                 const std::string& rig_path) {
  const auto dash = name.find('-');
  if (dash != std::string::npos && dash + 2 == name.size()) {
    const std::string sensor = name.substr(0, dash);
    const char axis = static_cast<char>(std::tolower(static_cast<unsigned char>(name[dash + 1])));
    for (std::size_t s = 0; s < rig.sensors.size(); ++s)
      if (rig.sensors[s].name == sensor)
        for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i)
          if (rig.sensors[s].elements[i].axis == axis)
            return {static_cast<int>(s), static_cast<int>(i)};
  }
  throw Error("element \"" + name + "\": not in " + rig_path +
              " (name it as sensor-axis, e.g. S0-X)");
}

CharacterizationSimResult simulate_characterization(const CharacterizationSimOptions& o,
                                                    const JobContext& job) {
  if (o.out_dir.empty()) throw Error("--out: no output directory given");
  if (!(o.duration_s > 0.0)) throw Error("--duration must be positive");
  sim::CharacterizationScenario sc = sim::table_a1_scenario(o.element);
  if (o.center_frequency_hz) sc.element.center_frequency_hz = *o.center_frequency_hz;
  if (o.bandwidth_hz) sc.element.bandwidth_hz = *o.bandwidth_hz;
  if (o.gain_db) sc.element.gain_db = *o.gain_db;
  if (o.sensitivity_v_per_t) sc.sensitivity_v_per_t = *o.sensitivity_v_per_t;
  sc.seed = o.seed;
  // The options' ranges (core/plausible_range.h) for a caller other than the
  // CLI; and the element must resonate below the sweep's Nyquist frequency.
  check_range(range::kDurationS, o.duration_s, "--duration");
  check_range(range::kCenterFrequencyHz, sc.element.center_frequency_hz, "--fc");
  check_range(range::kBandwidthHz, sc.element.bandwidth_hz, "--fb");
  check_range(range::kGainDb, sc.element.gain_db, "--gain");
  check_range(range::kSensitivityVPerT, sc.sensitivity_v_per_t, "--sensitivity");
  for (const auto& [name, hz] : {std::pair{"--fc", sc.element.center_frequency_hz},
                                 std::pair{"--fb", sc.element.bandwidth_hz}})
    if (!(hz < sc.sample_rate_hz / 2.0))
      throw Error(std::string(name) + ": " + std::to_string(std::lround(hz)) +
                  " Hz is not below the " + std::to_string(std::lround(sc.sample_rate_hz / 2.0)) +
                  " Hz Nyquist frequency of the simulated sweep");
  sim::CharacterizationSim simulator(sc);

  make_output_folder(o.out_dir);
  CharacterizationSimResult r;
  r.audio_path = (std::filesystem::path(o.out_dir) / "characterization.wav").string();
  r.truth_path = (std::filesystem::path(o.out_dir) / "truth.json").string();
  r.reference_sensitivity_v_per_t = sc.reference_sensitivity_v_per_t;
  OutputFile audio_out(r.audio_path, {}, o.force, FileKind::kAudio);
  OutputFile truth_out(r.truth_path, {}, o.force, FileKind::kJson);
  AudioWriter audio(audio_out.temp_path(), sim::CharacterizationSim::kChannels, sc.sample_rate_hz);
  const auto total = static_cast<std::size_t>(std::llround(o.duration_s * sc.sample_rate_hz));
  std::vector<float> block(2 * 4800);
  for (std::size_t done = 0; done < total;) {
    const std::size_t n = std::min<std::size_t>(4800, total - done);
    simulator.render(block.data(), n);
    audio.write(block.data(), static_cast<SampleIndex>(n));
    done += n;
    job.progress(static_cast<double>(done) / total);
    if (job.stop_requested()) {
      r.cancelled = true;  // the OutputFiles remove their temporary files
      return r;
    }
  }
  audio.close();

  const auto& t = simulator.truth();
  nlohmann::json truth = {{"format", "metrack-characterization-truth/1"},
                          {"element", o.element},
                          {"physical",
                           {{"center_frequency_hz", t.response.center_frequency_hz},
                            {"bandwidth_hz", t.response.bandwidth_hz},
                            {"gain_db", t.response.gain_db},
                            {"sensitivity_v_per_t", t.sensitivity_v_per_t}}},
                          {"peak_frequency_hz", t.peak_frequency_hz},
                          {"peak_sensitivity_v_per_t", t.peak_sensitivity_v_per_t},
                          {"reference_sensitivity_v_per_t", t.reference_sensitivity_v_per_t},
                          {"field_rms_t", t.field_rms_t},
                          {"sensor_channel", 0},
                          {"reference_channel", 1}};
  write_text(truth_out, truth.dump(2) + "\n");
  audio_out.commit();
  truth_out.commit();
  return r;
}

namespace {

// The sweep spans 6-9 kHz (paper 2.2) and the fit 7.3-7.9 kHz.
constexpr double kMinSweepSampleRateHz = 2.0 * 9000.0;

}  // namespace

CharacterizeReport run_characterize(const CharacterizeOptions& o, const JobContext& job) {
  if (o.reference_sensitivity_v_per_t && !(*o.reference_sensitivity_v_per_t > 0.0)) {
    char v[64];
    std::snprintf(v, sizeof v, "%g", *o.reference_sensitivity_v_per_t);
    throw Error(std::string("--reference-sensitivity ") + v + ": must be a positive number of V/T");
  }
  if (!o.rig_out_path.empty() && !o.update) throw Error("--rig-out needs --update");
  RawSampleReader sweep(o.audio_path, o.session_path, "characterize");
  // A characterization session brings its setup: the defaults of what the
  // command line does not give, so that a refit reproduces the run that wrote it.
  const bool stored = sweep.is_characterization_session();
  const CharacterizationSetup setup_in =
      stored ? sweep.characterization_setup() : CharacterizationSetup{};
  if (!o.reference_sensitivity_v_per_t && !stored)
    throw Error(
        "--reference-sensitivity: not given (the reference magnetometer's sensitivity, V/T)");
  const std::string element = !o.element.empty() ? o.element : stored ? setup_in.element : "";
  if (o.update && (o.rig_path.empty() || element.empty()))
    throw Error("--update needs --rig and --element");
  const double full_scale_v = sweep.is_session() ? sweep.session_rig().input_full_scale_v : 1.0;
  // What drove the coils during the sweep, where the input says (a session's
  // /stimulus, a characterization session's setup).
  const std::optional<SessionStimulus> stimulus = sweep.session_stimulus();
  const std::optional<bool> coils_driven =
      stimulus ? std::optional<bool>(stimulus->coils_driven) : setup_in.coils_driven;
  const std::vector<std::string> inputs = {sweep.origin(), o.rig_path};
  // Outputs are checked before the work, so a bad name costs nothing.
  std::optional<OutputFile> json_out;
  if (!o.out_path.empty()) json_out.emplace(o.out_path, inputs, o.force, FileKind::kJson, "--out");
  if (!o.rig_out_path.empty()) {
    if (same_path(o.rig_out_path, o.out_path))
      throw Error("--rig-out " + o.rig_out_path + ": the same file as --out");
    check_output_path(o.rig_out_path, inputs, o.force, FileKind::kJson, "--rig-out");
  }
  // A session is never replaced, forced or not: it may be a recording's only copy.
  std::optional<OutputFile> session_out;
  if (!o.session_out_path.empty())
    session_out.emplace(o.session_out_path, inputs, /*force=*/false, FileKind::kSession,
                        "--session-out");
  CharacterizeReport report;
  report.element = element;
  report.origin = sweep.origin();
  std::optional<Rig> rig;
  std::optional<Element> previous;
  if (!o.rig_path.empty()) {
    rig = read_rig_file(o.rig_path);
    if (!element.empty()) {
      try {
        const auto [s, i] = find_element(*rig, element, o.rig_path);  // fail early
        previous = rig->sensors[s].elements[i];
      } catch (const Error&) {
        // A stored element name that is not the rig's ("new sensor 7") only
        // matters when it is to be written.
        if (!o.element.empty() || o.update) throw;
      }
    }
    for (const auto& a : rig->actuators)
      for (const auto& c : a.coils) report.carriers_hz.push_back(c.frequency_hz);
  }
  characterization::CharacterizerConfig config;
  if (!report.carriers_hz.empty())
    config.carriers_hz = report.carriers_hz;
  else if (stored && !setup_in.carriers_hz.empty())
    config.carriers_hz = setup_in.carriers_hz;
  report.carriers_hz = config.carriers_hz;
  config.reference_sensitivity_v_per_t =
      o.reference_sensitivity_v_per_t.value_or(setup_in.reference_sensitivity_v_per_t);
  if (!(config.reference_sensitivity_v_per_t > 0.0))
    throw Error(sweep.origin() +
                ": the setup's reference_sensitivity_v_per_t is not positive (give "
                "--reference-sensitivity)");
  config.sensor_full_scale_v =
      o.sensor_full_scale_v.value_or(stored ? setup_in.sensor_full_scale_v : full_scale_v);
  config.reference_full_scale_v =
      o.reference_full_scale_v.value_or(stored ? setup_in.reference_full_scale_v : full_scale_v);

  const int ch = sweep.info().channels;
  for (int c : {o.sensor_channel, o.reference_channel})
    if (c < 0 || c >= ch)
      throw Error(sweep.origin() + ": has " + std::to_string(ch) + " channels, channel " +
                  std::to_string(c) + " was asked for");
  if (o.sensor_channel == o.reference_channel)
    throw Error("--sensor-channel and --reference-channel are both " +
                std::to_string(o.sensor_channel));
  if (sweep.info().sample_rate_hz < kMinSweepSampleRateHz) {
    char v[160];
    std::snprintf(v, sizeof v,
                  ": sample rate %g Hz; the 6-9 kHz sweep needs at least %g Hz (the rig runs at "
                  "48000 Hz)",
                  sweep.info().sample_rate_hz, kMinSweepSampleRateHz);
    throw Error(sweep.origin() + v);
  }
  config.welch.sample_rate_hz = sweep.info().sample_rate_hz;

  // The session written: the setup of this run (what a refit needs to give
  // the same numbers) and the two analyzed channels, as read.
  std::optional<CharacterizationSessionWriter> session_writer;
  if (session_out) {
    CharacterizationSetup setup = setup_in;
    setup.element = element;
    if (!stored) {
      setup.source = sweep.origin();
      setup.start_utc.clear();  // the writer's "now"
    }
    setup.sample_rate_hz = sweep.info().sample_rate_hz;
    setup.reference_sensitivity_v_per_t = config.reference_sensitivity_v_per_t;
    setup.sensor_full_scale_v = config.sensor_full_scale_v;
    setup.reference_full_scale_v = config.reference_full_scale_v;
    setup.carriers_hz = config.carriers_hz;
    if (stimulus) {
      setup.coils_driven = stimulus->coils_driven;
      setup.noise_rms_v = stimulus->helmholtz_noise_rms_v;
    }
    if (o.operator_name) setup.operator_name = *o.operator_name;
    if (o.notes) setup.notes = *o.notes;
    // The writer creates its file itself (and refuses an existing one): it
    // takes the name OutputFile reserved, which stays ours.
    ::unlink(session_out->temp_path().c_str());
    session_writer.emplace(session_out->temp_path(), setup);
  }
  std::string writer_error;
  try {
    characterization::Characterizer characterizer(config);
    constexpr SampleIndex kBlock = 4800;
    std::vector<float> block(static_cast<std::size_t>(ch) * kBlock), pair(2 * kBlock);
    const double total = std::max<double>(1.0, static_cast<double>(sweep.info().frames));
    SampleIndex done = 0;
    while (const SampleIndex n = sweep.read(block.data(), kBlock)) {
      characterizer.push_interleaved(block.data(), static_cast<std::size_t>(n), ch,
                                     o.sensor_channel, o.reference_channel);
      if (session_writer) {
        for (SampleIndex f = 0; f < n; ++f) {
          pair[2 * f] = block[static_cast<std::size_t>(f * ch + o.sensor_channel)];
          pair[2 * f + 1] = block[static_cast<std::size_t>(f * ch + o.reference_channel)];
        }
        try {
          session_writer->append(pair.data(), static_cast<std::size_t>(n));
        } catch (const Error& e) {
          writer_error = e.what();
          throw;
        }
      }
      done += n;
      job.progress(done / total);
      if (job.stop_requested()) {
        report.cancelled = true;  // nothing fitted, nothing written
        return report;            // (session_out removes the partial session)
      }
    }
    report.result = characterizer.finish();
  } catch (const Error& e) {
    const std::string msg = e.what();
    if (!writer_error.empty() || msg.rfind(sweep.origin(), 0) == 0) throw;
    throw Error(sweep.origin() + ": " + msg);
  }
  if (coils_driven.value_or(false))
    report.result.fit.warnings.push_back(
        sweep.origin() +
        ": the rig's coils were driven during this sweep (recorded with --coils-on): their "
        "carriers lie in the spectra next to the resonance; record it again without --coils-on");
  if (rig && !element.empty())
    report.quality = characterization::assess_fit(report.result.fit, previous, element);
  report.characterized_utc =
      stored && !setup_in.start_utc.empty() ? setup_in.start_utc : session::utc_now_iso8601();
  const auto absolute = [](const std::string& p) {
    return std::filesystem::absolute(p).lexically_normal().string();
  };
  if (session_out)
    report.characterization_session = absolute(o.session_out_path);
  else if (stored || sweep.is_session())
    report.characterization_session = absolute(sweep.origin());

  const std::string json_text = characterization_to_json(report).dump(2) + "\n";
  // Both complete before either is put in place.
  if (session_out) session_writer->finish(report.result.transfer, json_text, "characterized");
  if (json_out) {
    write_text(*json_out, json_text);
    json_out->commit();
  }
  if (session_out) {
    session_writer.reset();
    session_out->commit();
    report.session_written = o.session_out_path;
  }
  if (o.update) {
    if (!report.quality.passed() && !o.force) {
      report.update_refused = true;  // the rig stays as it is
      return report;
    }
    ElementUpdate u = element_update(element, report.result.fit);
    u.characterized_utc = report.characterized_utc;
    u.session_path = report.characterization_session;
    u.origin = sweep.origin();
    const RigUpdateReport w = write_elements_into_rig(o.rig_path, {u}, o.rig_out_path, o.force);
    report.rig_written = w.rig_written;
    report.rig_backup = w.rig_backup;
  }
  return report;
}

bool session_names_its_channels(const std::string& path) {
  if (is_characterization_session(path)) {
    (void)CharacterizationSessionReader(path);  // throws naming the damage
    return true;
  }
  try {
    (void)SessionReader(path);
    return false;  // an acquisition session: its channels are the rig's
  } catch (const Error&) {
    // Neither kind opens: the characterization reader's words say why
    // (missing, not HDF5, truncated or damaged, another format).
  }
  (void)CharacterizationSessionReader(path);
  return true;
}

EarlierCharacterization read_earlier_characterization(const std::string& path) {
  const CharacterizationSessionReader reader(path);
  const CharacterizationSessionData data = reader.read_all();
  if (!data.has_results || data.fit_json.empty())
    throw Error(path + ": this characterization session holds no fit (" +
                (data.end_reason.empty() ? std::string("never closed") : data.end_reason) + ")");
  nlohmann::json fit;
  try {
    fit = parse_json_text(data.fit_json, path + ": /results/fit_json");
  } catch (const nlohmann::json::exception& e) {
    // The parser's words without its "[json.exception.parse_error.101] " tag.
    std::string what = e.what();
    if (what.rfind("[json.exception.", 0) == 0 && what.find("] ") != std::string::npos)
      what = what.substr(what.find("] ") + 2);
    throw Error(path + ": /results/fit_json is not valid JSON (" + what + ")");
  }
  const auto number = [&](const char* key) {
    if (!fit.contains(key) || !fit[key].is_number())
      throw Error(path + ": /results/fit_json has no number \"" + key + "\"");
    return fit[key].get<double>();
  };
  EarlierCharacterization e;
  e.element = data.setup.element;
  e.values.center_frequency_hz = number("center_frequency_hz");
  e.values.bandwidth_hz = number("bandwidth_hz");
  e.values.gain_db = number("gain_db");
  e.values.sensitivity_v_per_t = number("sensitivity_v_per_t");
  e.session_path = path;
  e.start_utc = data.setup.start_utc;
  return e;
}

ElementUpdate element_update(const std::string& element, const characterization::SensorFit& fit) {
  ElementUpdate u;
  u.element = element;
  u.response = fit.response;
  u.sensitivity_v_per_t = fit.sensitivity_v_per_t;
  u.carrier_phase_rad = fit.carrier_phase_rad;
  u.carriers_hz = fit.carrier_hz;
  return u;
}

RigUpdateReport write_elements_into_rig(const std::string& rig_path,
                                        const std::vector<ElementUpdate>& updates,
                                        const std::string& out_path, bool force,
                                        const std::string& out_name) {
  if (updates.empty()) throw Error(rig_path + ": no element to write");
  Rig rig = read_rig_file(rig_path);
  std::vector<double> rig_carriers;
  for (const auto& a : rig.actuators)
    for (const auto& c : a.coils) rig_carriers.push_back(c.frequency_hz);
  std::vector<std::string> inputs = {rig_path};
  std::vector<std::pair<int, int>> where;
  RigUpdateReport report;
  for (const ElementUpdate& u : updates) {
    const auto at = find_element(rig, u.element, rig_path);
    for (std::size_t k = 0; k < where.size(); ++k)
      if (where[k] == at)
        throw Error(rig_path + ": " + u.element + " is written twice (also as " +
                    updates[k].element + ")");
    where.push_back(at);
    bool same = u.carriers_hz.size() == rig_carriers.size() &&
                u.carrier_phase_rad.size() == rig_carriers.size();
    for (std::size_t k = 0; same && k < rig_carriers.size(); ++k)
      same = std::abs(u.carriers_hz[k] - rig_carriers[k]) <= 1e-6;
    if (!same)
      throw Error(
          u.element + ": its carrier phases (" + std::to_string(u.carrier_phase_rad.size()) +
          ") are not for the carriers of " + rig_path + " (" + std::to_string(rig_carriers.size()) +
          " coils); characterize it with that rig's carriers; " + rig_path + " is unchanged");
    if (!u.origin.empty()) inputs.push_back(u.origin);
    Element& e = rig.sensors[at.first].elements[at.second];
    e.center_frequency_hz = std::round(u.response.center_frequency_hz * 1000.0) / 1000.0;
    e.bandwidth_hz = std::round(u.response.bandwidth_hz * 1000.0) / 1000.0;
    e.gain_db = std::round(u.response.gain_db * 1000.0) / 1000.0;
    e.sensitivity_v_per_t = std::round(u.sensitivity_v_per_t);
    e.carrier_phase_rad = u.carrier_phase_rad;
    report.elements.push_back(u.element);
  }
  // The two keys metrack does not model (docs/user/formats/formats.md): written into the
  // element objects of the document, which keeps every other key.
  nlohmann::json doc = rig_to_json(rig);
  for (std::size_t k = 0; k < updates.size(); ++k) {
    auto& je = doc["sensors"][static_cast<std::size_t>(where[k].first)]["elements"]
                  [static_cast<std::size_t>(where[k].second)];
    je["characterized_utc"] = updates[k].characterized_utc.empty() ? session::utc_now_iso8601()
                                                                   : updates[k].characterized_utc;
    if (updates[k].session_path.empty())
      je.erase("characterization_session");
    else
      je["characterization_session"] = updates[k].session_path;
  }
  const std::string text = doc.dump(2) + "\n";
  // What is written must read back as a valid rig.
  try {
    parse_rig(text, rig_path);
  } catch (const Error& err) {
    throw Error(std::string("the updated rig would not be valid; ") + rig_path +
                " is unchanged: " + err.what());
  }
  if (out_path.empty()) {
    std::vector<std::string> origins(inputs.begin() + 1, inputs.end());
    OutputFile out(rig_path, origins, /*force=*/true, FileKind::kJson, "--rig");
    write_text(out, text);
    report.rig_backup = out.commit_keeping_backup();
    report.rig_written = rig_path;
  } else {
    write_text_output(out_path, text, inputs, force, FileKind::kJson, out_name);
    report.rig_written = out_path;
  }
  return report;
}

nlohmann::json characterization_to_json(const CharacterizeReport& r) {
  const auto& fit = r.result.fit;
  nlohmann::json phases = nlohmann::json::array(), residual = nlohmann::json::array();
  for (double p : fit.carrier_phase_rad) phases.push_back(rad_to_deg(p));
  for (double d : fit.carrier_residual_db) residual.push_back(d);
  return {{"format", kCharacterizationFormat},
          {"software_version", version_string()},  // the metrack that wrote it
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
            {"bandpass",
             {{"center_frequency_hz", fit.bandpass.response.center_frequency_hz},
              {"bandwidth_hz", fit.bandpass.response.bandwidth_hz},
              {"gain_db", fit.bandpass.response.gain_db}}},
            {"sweep",
             {{"center_frequency_hz", fit.sweep.response.center_frequency_hz},
              {"bandwidth_hz", fit.sweep.response.bandwidth_hz},
              {"gain_db", fit.sweep.response.gain_db}}}}},
          {"warnings", fit.warnings},
          {"source", r.origin},
          {"quality", {{"passed", r.quality.passed()}, {"problems", r.quality.problems}}}};
}

std::string format_characterization(const CharacterizeReport& r) {
  const auto& fit = r.result.fit;
  std::string out;
  char line[200];
  std::snprintf(line, sizeof line,
                "element %s: %.1f s of sweep, %zu Welch segments, coherence %.4f\n",
                r.element.empty() ? "(unnamed)" : r.element.c_str(),
                static_cast<double>(r.result.frames) / r.result.transfer.sample_rate_hz,
                fit.segments, fit.mean_coherence);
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
  for (const auto& p : r.quality.problems) out += "quality: " + p + "\n";
  return out;
}

}  // namespace metrack::io
