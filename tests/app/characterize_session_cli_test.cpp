// The characterization session through the command line: `characterize
// --session-out` writes the sweep's two channels, the setup, the spectra and
// the fit; `characterize --session` refits it to the same numbers; --update
// records characterized_utc and characterization_session in the rig; and
// write_elements_into_rig, the one path a rig is updated through.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "core/error.h"
#include "core/units.h"
#include "io/audio_file.h"
#include "io/jobs/characterize_job.h"
#include "io/rig_json.h"
#include "io/session_h5/characterization_session.h"
#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::run;
using nlohmann::json;

json read_json(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

json element_json(const std::string& rig_path, int sensor, int element) {
  return read_json(rig_path)["sensors"][sensor]["elements"][element];
}

std::string absolute(const std::string& p) {
  return fs::absolute(p).lexically_normal().string();
}

void expect_relative(double got, double want, const std::string& what) {
  EXPECT_LE(std::abs(got - want), 1e-9 * std::abs(want)) << what << ": " << got << " vs " << want;
}

// One simulated sweep of S1-Y and a simulated rig, shared by the tests.
class CharacterizeSessionCli : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new metrack::test::TempDir;
    const std::string d = dir_->path().string();
    ASSERT_EQ(run("simulate --scenario static --duration 1 --out " + d + "/rig").exit_code, 0);
    const auto sim = run(
        "simulate --scenario characterization --element S1-Y --duration 30 --seed 4 --out " + d);
    ASSERT_EQ(sim.exit_code, 0) << sim.output;
    truth_ = new json(read_json(d + "/truth.json"));
  }
  static void TearDownTestSuite() {
    delete truth_;
    delete dir_;
  }
  static std::string wav() { return dir_->path().string() + "/characterization.wav"; }
  static std::string rig() { return dir_->path().string() + "/rig/rig.json"; }
  static std::string reference_sensitivity() {
    return std::to_string((*truth_)["reference_sensitivity_v_per_t"].get<double>());
  }
  std::string file(const std::string& name) const { return local_.file(name); }

  static metrack::test::TempDir* dir_;
  static json* truth_;
  metrack::test::TempDir local_;
};
metrack::test::TempDir* CharacterizeSessionCli::dir_ = nullptr;
json* CharacterizeSessionCli::truth_ = nullptr;

TEST_F(CharacterizeSessionCli, SessionOutHoldsTheSweepAndRefitsToTheSameNumbers) {
  const std::string c = file("c.h5"), p1 = file("p1.json"), p2 = file("p2.json");
  const auto w = run("characterize --audio " + wav() +
                     " --sensor-channel 0 --reference-channel 1 --reference-sensitivity " +
                     reference_sensitivity() + " --out " + p1 + " --session-out " + c +
                     " --element S1-Y --operator ann --notes 'coil A, 2nd run' --rig " + rig());
  ASSERT_EQ(w.exit_code, 0) << w.output;
  EXPECT_NE(w.output.find("wrote " + c), std::string::npos) << w.output;
  const json first = read_json(p1);

  // The session: the setup of the run, the two channels exactly as in the
  // recording, and the fit as --out wrote it.
  {
    const metrack::io::CharacterizationSessionReader r(c);
    const auto& s = r.setup();
    EXPECT_EQ(s.element, "S1-Y");
    EXPECT_EQ(s.operator_name, "ann");
    EXPECT_EQ(s.notes, "coil A, 2nd run");
    EXPECT_EQ(s.source, wav());
    EXPECT_EQ(s.sample_rate_hz, 48000.0);
    EXPECT_EQ(s.reference_sensitivity_v_per_t, std::stod(reference_sensitivity()));
    EXPECT_EQ(s.sensor_full_scale_v, 1.0);
    EXPECT_EQ(s.carriers_hz, first["carriers_hz"].get<std::vector<double>>());
    EXPECT_EQ(r.end_reason(), "characterized");
    metrack::io::AudioReader audio(wav());
    ASSERT_EQ(r.frames(), audio.info().frames);
    std::vector<float> a(static_cast<std::size_t>(2 * r.frames())), b(a.size());
    ASSERT_EQ(audio.read(a.data(), r.frames()), r.frames());
    ASSERT_EQ(r.read_raw(0, r.frames(), b.data()), r.frames());
    EXPECT_EQ(a, b);
    const auto d = r.read_all();
    ASSERT_TRUE(d.has_results);
    EXPECT_EQ(json::parse(d.fit_json), first);
    // The stored spectra are the sweep's: 0.25 Hz bins, the transfer
    // function's peak at the simulator's true resonance.
    EXPECT_EQ(d.transfer.bin_hz, 0.25);
    EXPECT_EQ(d.transfer.segments, first["fit"]["segments"].get<std::size_t>());
    std::size_t peak = 0;
    for (std::size_t k = 0; k < d.transfer.frequency_hz.size(); ++k)
      if (d.transfer.frequency_hz[k] > 7300 && d.transfer.frequency_hz[k] < 7900 &&
          std::abs(d.transfer.h_v_per_t[k]) > std::abs(d.transfer.h_v_per_t[peak]))
        peak = k;
    EXPECT_NEAR(d.transfer.frequency_hz[peak], (*truth_)["peak_frequency_hz"].get<double>(), 0.5);
  }

  // Refit: no channels, no reference sensitivity, no rig: all from the file.
  const auto refit = run("characterize --session " + c + " --out " + p2);
  ASSERT_EQ(refit.exit_code, 0) << refit.output;
  const json second = read_json(p2);
  EXPECT_EQ(second["element"], "S1-Y");
  for (const char* key : {"center_frequency_hz", "bandwidth_hz", "gain_db", "sensitivity_v_per_t"})
    expect_relative(second[key].get<double>(), first[key].get<double>(), key);
  ASSERT_EQ(second["carrier_phase_deg"].size(), 6u);
  for (std::size_t k = 0; k < 6; ++k)
    expect_relative(second["carrier_phase_deg"][k].get<double>(),
                    first["carrier_phase_deg"][k].get<double>(), "carrier_phase_deg");
  // A real fit of the sweep, not two copies of one wrong number.
  EXPECT_NEAR(second["center_frequency_hz"].get<double>(),
              (*truth_)["peak_frequency_hz"].get<double>(), 0.3);
  EXPECT_NEAR(second["sensitivity_v_per_t"].get<double>() /
                  (*truth_)["peak_sensitivity_v_per_t"].get<double>(),
              1.0, 0.03);

  // Given explicitly, the reference sensitivity overrides the stored one.
  const auto doubled =
      run("characterize --session " + c + " --reference-sensitivity " +
          std::to_string(2 * std::stod(reference_sensitivity())) + " --out " + file("p3.json"));
  ASSERT_EQ(doubled.exit_code, 0) << doubled.output;
  EXPECT_NEAR(read_json(file("p3.json"))["sensitivity_v_per_t"].get<double>() /
                  first["sensitivity_v_per_t"].get<double>(),
              2.0, 1e-6);
}

TEST_F(CharacterizeSessionCli, NeverReplacesASessionAndNeverAnInput) {
  const std::string c = file("c.h5");
  const std::string args = "characterize --audio " + wav() +
                           " --sensor-channel 0 --reference-channel 1 --reference-sensitivity " +
                           reference_sensitivity();
  ASSERT_EQ(run(args + " --session-out " + c).exit_code, 0);
  const auto size = fs::file_size(c);
  const auto mtime = fs::last_write_time(c);
  for (const char* force : {"", " --force"}) {
    const auto again = run(args + " --session-out " + c + force);
    EXPECT_NE(again.exit_code, 0) << again.output;
    EXPECT_NE(again.output.find(c), std::string::npos) << again.output;
    EXPECT_NE(again.output.find("never overwrites"), std::string::npos) << again.output;
  }
  const auto self = run("characterize --session " + c + " --session-out " + c);
  EXPECT_NE(self.exit_code, 0);
  EXPECT_NE(self.output.find("input"), std::string::npos) << self.output;
  EXPECT_EQ(fs::file_size(c), size);
  EXPECT_EQ(fs::last_write_time(c), mtime);
  // A failed fit (a sweep too short for 0.25 Hz bins) writes no session and
  // leaves no partial file.
  const std::string short_wav = file("short.wav");
  {
    metrack::io::AudioReader in(wav());
    std::vector<float> v(2 * 5 * 48000);
    in.read(v.data(), 5 * 48000);
    metrack::io::AudioWriter out(short_wav, 2, 48000);
    out.write(v.data(), 5 * 48000);
    out.close();
  }
  const auto bad = run("characterize --audio " + short_wav +
                       " --sensor-channel 0 --reference-channel 1 --reference-sensitivity " +
                       reference_sensitivity() + " --session-out " + file("bad.h5"));
  EXPECT_NE(bad.output.find("too short"), std::string::npos) << bad.output;
  EXPECT_NE(bad.exit_code, 0) << bad.output;
  for (const auto& e : fs::directory_iterator(local_.path()))
    EXPECT_EQ(e.path().filename().string().find("bad.h5"), std::string::npos) << e.path();
  // Channels are required unless the input names them.
  const auto no_channels =
      run("characterize --audio " + wav() + " --reference-sensitivity " + reference_sensitivity());
  EXPECT_NE(no_channels.exit_code, 0);
  EXPECT_NE(no_channels.output.find("--sensor-channel"), std::string::npos) << no_channels.output;
}

TEST_F(CharacterizeSessionCli, UpdateRecordsWhenAndFromWhichSession) {
  const std::string r = file("rig.json"), c = file("c.h5");
  fs::copy_file(rig(), r);
  const std::string args = "characterize --audio " + wav() +
                           " --sensor-channel 0 --reference-channel 1 --reference-sensitivity " +
                           reference_sensitivity() + " --rig " + r + " --element S1-Y --update";
  // Written as a session: the element names it.
  const auto w = run(args + " --session-out " + c);
  ASSERT_EQ(w.exit_code, 0) << w.output;
  const std::string start = metrack::io::CharacterizationSessionReader(c).setup().start_utc;
  json e = element_json(r, 1, 1);
  EXPECT_EQ(e["characterization_session"], absolute(c));
  const std::string written_utc = e["characterized_utc"].get<std::string>();
  EXPECT_EQ(written_utc.size(), 24u) << written_utc;  // 2026-12-16T10:00:00.123Z
  EXPECT_EQ(written_utc.back(), 'Z');
  EXPECT_FALSE(element_json(r, 1, 0).contains("characterized_utc"));
  EXPECT_FALSE(element_json(r, 0, 0).contains("characterization_session"));
  EXPECT_NO_THROW(metrack::io::read_rig_file(r));

  // From the session: the element and the time of the sweep come from it.
  const std::string r2 = file("rig2.json");
  fs::copy_file(rig(), r2);
  const auto refit = run("characterize --session " + c + " --rig " + r2 + " --update");
  ASSERT_EQ(refit.exit_code, 0) << refit.output;
  e = element_json(r2, 1, 1);
  EXPECT_EQ(e["characterization_session"], absolute(c));
  EXPECT_EQ(e["characterized_utc"], start);
  EXPECT_EQ(e["center_frequency_hz"], element_json(r, 1, 1)["center_frequency_hz"]);
  EXPECT_EQ(e["carrier_phase_deg"], element_json(r, 1, 1)["carrier_phase_deg"]);

  // From the audio file alone: no session to name; the old key goes.
  const auto plain = run(args);
  ASSERT_EQ(plain.exit_code, 0) << plain.output;
  e = element_json(r, 1, 1);
  EXPECT_FALSE(e.contains("characterization_session")) << e.dump();
  EXPECT_GE(e["characterized_utc"].get<std::string>(), written_utc);
  EXPECT_NO_THROW(metrack::io::read_rig_file(r));
}

TEST(WriteElementsIntoRig, WritesSeveralElementsAtOnceOrNone) {
  metrack::test::TempDir dir;
  const std::string d = dir.path().string();
  ASSERT_EQ(run("simulate --scenario static --duration 1 --out " + d).exit_code, 0);
  const std::string rig = d + "/rig.json", out = d + "/new.json";
  const metrack::Rig before = metrack::io::read_rig_file(rig);
  std::vector<double> carriers;
  for (const auto& a : before.actuators)
    for (const auto& coil : a.coils) carriers.push_back(coil.frequency_hz);

  const auto update = [&](const std::string& name, double fc) {
    metrack::io::ElementUpdate u;
    u.element = name;
    u.response.center_frequency_hz = fc + 0.00049;
    u.response.bandwidth_hz = 9.87654;
    u.response.gain_db = -41.23456;
    u.response.sample_rate_hz = 48000.0;
    u.sensitivity_v_per_t = 123456.7;
    for (std::size_t k = 0; k < carriers.size(); ++k)
      u.carrier_phase_rad.push_back(-1.5 - 0.01 * static_cast<double>(k));
    u.carriers_hz = carriers;
    u.characterized_utc = "2026-12-16T10:00:00.123Z";
    u.session_path = "/data/" + name + ".h5";
    return u;
  };
  const auto report = metrack::io::write_elements_into_rig(
      rig, {update("S0-X", 7480.0), update("S2-Z", 7710.0)}, out, false);
  EXPECT_EQ(report.rig_written, out);
  EXPECT_EQ(report.elements, (std::vector<std::string>{"S0-X", "S2-Z"}));
  const metrack::Rig after = metrack::io::read_rig_file(out);
  const auto& x = after.sensors[0].elements[0];
  EXPECT_DOUBLE_EQ(x.center_frequency_hz, 7480.0);
  EXPECT_DOUBLE_EQ(x.bandwidth_hz, 9.877);
  EXPECT_DOUBLE_EQ(x.gain_db, -41.235);
  EXPECT_DOUBLE_EQ(x.sensitivity_v_per_t, 123457.0);
  ASSERT_TRUE(x.carrier_phase_rad.has_value());
  EXPECT_NEAR((*x.carrier_phase_rad)[3], -1.53, 1e-9);
  EXPECT_DOUBLE_EQ(after.sensors[2].elements[2].center_frequency_hz, 7710.0);
  EXPECT_EQ(after.sensors[1].elements[1].center_frequency_hz,
            before.sensors[1].elements[1].center_frequency_hz);
  const json doc = read_json(out);
  EXPECT_EQ(doc["sensors"][0]["elements"][0]["characterization_session"], "/data/S0-X.h5");
  EXPECT_EQ(doc["sensors"][2]["elements"][2]["characterized_utc"], "2026-12-16T10:00:00.123Z");
  EXPECT_FALSE(doc["sensors"][1]["elements"][1].contains("characterized_utc"));

  // Refused, with nothing written: an element twice, carriers not the rig's,
  // an existing --rig-out without force.
  const auto refused = [&](const std::vector<metrack::io::ElementUpdate>& u, const std::string& o,
                           const std::string& why) {
    const std::string msg = metrack::test::error_message(
        [&] { metrack::io::write_elements_into_rig(rig, u, o, false); });
    EXPECT_NE(msg.find(why), std::string::npos) << msg;
  };
  const std::string other = d + "/other.json";
  refused({update("S0-X", 7480.0), update("S0-X", 7481.0)}, other, "twice");
  auto wrong = update("S1-Y", 7666.0);
  wrong.carriers_hz[2] += 5.0;
  refused({wrong}, other, "carriers");
  refused({update("S1-Y", 7666.0)}, out, "exists");
  EXPECT_FALSE(fs::exists(other));
  EXPECT_EQ(metrack::io::read_rig_file(rig).sensors[0].elements[0].center_frequency_hz,
            before.sensors[0].elements[0].center_frequency_hz);
}

}  // namespace
