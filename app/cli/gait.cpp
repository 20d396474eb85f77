// metrack gait: the gait parameters of a walking session.
#include <cmath>
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "app/cli/common.h"
#include "core/plausible_range.h"
#include "io/jobs/gait.h"
#include "io/output_file.h"

namespace metrack::app {

void add_gait(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    io::GaitOptions gait;
    std::string json, band;
    bool force = false, detected = false;
    double from = std::nan(""), to = std::nan("");
  };
  const auto s = std::make_shared<State>();
  auto& gait = s->gait;
  auto* gait_cmd = app.add_subcommand(
      "gait", "Gait parameters of a session: strides, cadence, step time, ranges, symmetry");
  gait_cmd->add_option("--session", gait.session_path, "HDF5 session of walking")->required();
  gait_cmd->add_option("--left", gait.left_pair,
                       "Left knee pair (thigh-shank), e.g. A1-S0 (default: from the rig's "
                       "placements)");
  gait_cmd->add_option("--right", gait.right_pair, "Right knee pair (default: from the rig)");
  gait_cmd->add_option("--from", s->from, "Start of the part analysed, session seconds")
      ->check(plausible(range::kTimeS));
  gait_cmd->add_option("--to", s->to, "End of the part analysed, session seconds")
      ->check(plausible(range::kTimeS));
  gait_cmd->add_flag("--reference", gait.reference,
                     "Analyse the stored reference distances instead of the measured ones");
  gait_cmd->add_option("--band", s->band,
                       "Mark the parameters against a normative band: a built-in name "
                       "(default, terrier2011-treadmill, schwartz2008-free) or a band .json file");
  gait_cmd->add_flag("--detected", s->detected,
                     "Use the detector's stride events alone, without the edits kept beside the "
                     "session (metrack gait-events)");
  gait_cmd->add_option("--static", gait.static_path,
                       "Static trial (task \"static\", same subject and rig): adds the knee "
                       "angles");
  gait_cmd->add_option("--json", s->json, "Write everything (per stride, curves) as JSON");
  gait_cmd->add_flag("--force", s->force, "Replace an existing --json");

  run.add(gait_cmd, [s]() -> Outcome {
    auto& gait = s->gait;
    if (std::isfinite(s->from)) gait.from_s = s->from;
    if (std::isfinite(s->to)) gait.to_s = s->to;
    if (s->detected) gait.stride_edits.emplace();
    // A bad --json is refused before the session is read.
    std::optional<io::OutputFile> json_out;
    std::vector<std::string> inputs{gait.session_path};
    if (!gait.static_path.empty()) inputs.push_back(gait.static_path);
    if (!s->json.empty())
      json_out.emplace(s->json, inputs, s->force, io::FileKind::kJson, "--json");
    // A band that does not load is refused before the session is read too.
    std::optional<io::BandFile> band;
    if (!s->band.empty()) band = io::load_band(s->band);
    const io::BandFile* b = band ? &*band : nullptr;
    const auto r = io::run_gait(gait);
    std::fputs(io::format_gait_report(r, b).c_str(), stdout);
    if (json_out) {
      io::write_text(*json_out, io::gait_report_json(r, b));
      json_out->commit();
      std::printf("wrote %s\n", s->json.c_str());
    }
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
