// The command line's plugins (io/plugin_library.h, decision 0033): Qt and
// PortAudio are loaded only by the commands that use them, from the program's
// folder or the installed layout's lib folder. Each case runs a copy of the
// program in a folder of its own, with or without the plugin beside it.
#include <filesystem>
#include <fstream>
#include <string>

#include <gtest/gtest.h>

#include "tests/support/cli_runner.h"
#include "tests/support/temp_dir.h"

namespace {

namespace fs = std::filesystem;
using metrack::test::run;
using metrack::test::run_program;

// A copy of the program at dir/bin/metrack; the path returned.
std::string copy_program(const metrack::test::TempDir& dir) {
  fs::create_directories(dir.path() / "bin");
  const fs::path copy = dir.path() / "bin" / "metrack";
  fs::copy_file(METRACK_CLI, copy);
  return copy.string();
}

// A sim session of `seconds` recorded by the build's own program.
std::string record_session(const metrack::test::TempDir& dir, int seconds) {
  const std::string s = dir.file("walk.h5");
  const auto r = run("record --device sim --fast --duration " + std::to_string(seconds) +
                     " --subject P01 --task walk --out " + s);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return s;
}

TEST(PluginCli, WithoutItsPluginsTheProgramRunsAndNamesThePluginACommandNeeds) {
  const metrack::test::TempDir dir;
  const std::string metrack = copy_program(dir);
  const auto v = run_program(metrack + " --version");
  EXPECT_EQ(v.exit_code, 0) << v.output;
  EXPECT_EQ(v.output.rfind("metrack ", 0), 0u) << v.output;
  const auto sim = run_program(metrack + " simulate --duration 1 --seed 1 --out " + dir.file("d"));
  ASSERT_EQ(sim.exit_code, 0) << sim.output;

  const auto devices = run_program(metrack + " devices");
  EXPECT_NE(devices.exit_code, 0);
  EXPECT_NE(devices.output.find("needs the plugin metrack-portaudio.so"), std::string::npos)
      << devices.output;
  EXPECT_NE(devices.output.find((dir.path() / "bin").string()), std::string::npos)
      << devices.output;

  const std::string out = dir.file("s.h5");
  const auto rec = run_program(metrack + " record --device portaudio --rig " +
                               dir.file("d/rig.json") + " --duration 1 --out " + out);
  EXPECT_NE(rec.exit_code, 0);
  EXPECT_NE(rec.output.find("metrack-portaudio.so"), std::string::npos) << rec.output;
  EXPECT_FALSE(fs::exists(out));

#ifdef METRACK_REPORT_PLUGIN
  const std::string session = record_session(dir, 5);
  const std::string pdf = dir.file("r.pdf");
  const auto e = run_program(metrack + " export --session " + session + " --report " + pdf);
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.output.find("metrack export --report needs the plugin metrack-report.so"),
            std::string::npos)
      << e.output;
  EXPECT_FALSE(fs::exists(pdf));
#endif
}

#ifdef METRACK_REPORT_PLUGIN
// The report through the plugin, found where `cmake --install` puts it
// (bin/metrack and lib/.../metrack/metrack-report.so): the PDF is written.
TEST(PluginCli, ReportIsWrittenThroughThePluginOfTheInstalledLayout) {
  const metrack::test::TempDir dir;
  const std::string metrack = copy_program(dir);
  const fs::path plugins = (dir.path() / "bin" / METRACK_PLUGIN_RELATIVE_DIR).lexically_normal();
  fs::create_directories(plugins);
  fs::copy_file(METRACK_REPORT_PLUGIN, plugins / "metrack-report.so");
  const std::string session = record_session(dir, 40);
  const std::string pdf = dir.file("r.pdf");
  const auto e = run_program(metrack + " export --session " + session + " --report " + pdf);
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("wrote " + pdf + ": 2 pages"), std::string::npos) << e.output;
  const auto text = run_program("pdftotext -layout " + pdf + " -");
  ASSERT_EQ(text.exit_code, 0) << "pdftotext (poppler-utils): " << text.output;
  EXPECT_NE(text.output.find("P01"), std::string::npos) << text.output;
}

// A file of the plugin's name that is not that plugin is refused by name,
// before the session is read or anything is written.
TEST(PluginCli, AFileThatIsNotThePluginIsRefusedByName) {
  const metrack::test::TempDir dir;
  const std::string metrack = copy_program(dir);
  const std::string session = record_session(dir, 5);
  const std::string pdf = dir.file("r.pdf");
  const fs::path plugin = dir.path() / "bin" / "metrack-report.so";

  std::ofstream(plugin) << "not a shared object\n";
  auto e = run_program(metrack + " export --session " + session + " --report " + pdf);
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.output.find(plugin.string() + ": cannot load the plugin"), std::string::npos)
      << e.output;

  // Another plugin of this build: loads, but has no report entry.
  fs::copy_file(METRACK_PORTAUDIO_PLUGIN, plugin, fs::copy_options::overwrite_existing);
  e = run_program(metrack + " export --session " + session + " --report " + pdf);
  EXPECT_NE(e.exit_code, 0);
  EXPECT_NE(e.output.find("metrack-report.so: the plugin has no metrack_report_plugin_v1"),
            std::string::npos)
      << e.output;
  EXPECT_FALSE(fs::exists(pdf));
}
#endif

}  // namespace
