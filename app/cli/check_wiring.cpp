// metrack check-wiring: one tone on each coil's output in turn, every input measured, the
// result compared with the rig file (io/jobs/check_wiring.h).
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/error.h"
#include "io/jobs/check_wiring.h"
#include "io/output_file.h"

namespace metrack::app {

void add_check_wiring(CLI::App& app, Commands& run) {
  struct State {
    io::CheckWiringOptions o;
    std::string device_spec = "sim";
    std::string out_path;
    bool json = false;
  };
  const auto s = std::make_shared<State>();
  auto& o = s->o;
  auto* cmd = app.add_subcommand(
      "check-wiring",
      "Play a short tone on each coil's output in turn, measure every input, and compare with "
      "the rig file (exit status 1 where they disagree)");
  cmd->add_option("--device", s->device_spec, "sim or portaudio[:NAME]")->capture_default_str();
  cmd->add_option("--rig", o.source.rig_path,
                  "rig.json (required for an audio interface; sim: the simulated rig's own)");
  cmd->add_option("--host-api", o.source.host_api, "portaudio: host API (ALSA, JACK, ...)");
  cmd->add_option("--latency", o.source.latency_s, "portaudio: suggested latency in seconds")
      ->capture_default_str();
  cmd->add_option("--tone", o.tone_s, "Seconds of tone analysed per output (0.1 to 10)")
      ->capture_default_str();
  cmd->add_option("--level", o.level_dbfs,
                  "Peak level of the tone in dBFS (-80 to 0); never above the coil's own drive")
      ->capture_default_str();
  cmd->add_flag("--coils-only", o.coils_only,
                "Report sensor elements that hear no coil without counting them as "
                "disagreements (coils cabled, sensors not yet)");
  cmd->add_flag("--json", s->json, "Print the report as JSON instead of words");
  cmd->add_option("--out", s->out_path,
                  "Also write the JSON report to this file (never overwritten; "
                  "`metrack devices --wiring` reads it)");
  cmd->add_option("--seed", o.source.simulation.seed, "sim: noise seed")
      ->check(seed_value())
      ->capture_default_str();
  cmd->add_option("--rig-seed", o.source.simulation.rig_seed, "sim: hardware seed")
      ->check(seed_value())
      ->capture_default_str();

  run.add(cmd, [s, cmd]() -> Outcome {
    auto& o = s->o;
    io::parse_device_spec(s->device_spec, o.source);
    if (o.source.kind != io::SourceKind::kSimulated)
      for (const char* name : {"--seed", "--rig-seed"})
        if (cmd->count(name) > 0)
          throw Error("--device " + s->device_spec + ": " + name + " applies to --device sim");
    if (o.source.kind == io::SourceKind::kSimulated && cmd->count("--latency") > 0)
      throw Error("--device sim: --latency applies to an audio interface");
    if (!s->out_path.empty()) {
      std::vector<std::string> inputs;
      if (!o.source.rig_path.empty()) inputs.push_back(o.source.rig_path);
      io::check_output_path(s->out_path, inputs, false, io::FileKind::kJson, "wiring report");
    }
    const io::CheckWiringResult r = io::check_wiring(o, cli_job("check-wiring"));
    if (r.cancelled) return interrupted("the wiring check did not finish; nothing written");
    const std::string json = io::wiring_report_json(r);
    if (s->json) {
      std::fputs(json.c_str(), stdout);
    } else {
      std::printf("wiring check on %s (%d inputs, %d outputs), rig %s:\n", r.device.c_str(),
                  r.info.input_channels, r.info.output_channels,
                  r.rig_path.empty() ? "of the simulator" : r.rig_path.c_str());
      for (const auto& line : r.report.lines()) std::printf("  %s\n", line.c_str());
    }
    std::fflush(stdout);  // the report before stderr's "wrote" line
    if (!s->out_path.empty()) {
      std::vector<std::string> inputs;
      if (!o.source.rig_path.empty()) inputs.push_back(o.source.rig_path);
      io::write_text_output(s->out_path, json, inputs, false, io::FileKind::kJson,
                            "wiring report");
      std::fprintf(stderr, "wrote %s\n", s->out_path.c_str());
    }
    return r.agrees() ? Outcome::kOk : Outcome::kFailed;
  });
}

}  // namespace metrack::app
