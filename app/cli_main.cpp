// metrack: the command line (docs/user/cli.md). Thin: parses arguments, calls the jobs
// in io/jobs that the GUI uses too, prints results; any error becomes one
// message on stderr and a non-zero exit. Each subcommand is declared and run
// in its own file under app/cli/; app/cli/common.h maps its outcome to the
// exit status.
#include <string>

#include <CLI/CLI.hpp>

#include "app/cli/common.h"
#include "io/version.h"

int main(int argc, char** argv) {
  using namespace metrack::app;
  catch_interrupts();
  Commands run;
  run.program = argv[0];
  CLI::App app{"metrack: magnetoelectric distance tracking"};
  app.require_subcommand(1);
  // "metrack 0.2.0 (git 365d5d6-dirty)"; without git "metrack 0.2.0" (io/version.h).
  app.set_version_flag("--version", std::string("metrack ") + metrack::io::version_string());

  // In this order in --help.
  add_simulate(app, run);
  add_process(app, run);
  add_characterize(app, run);
  add_calibrate(app, run);
  add_study(app, run);
  add_devices(app, run);
  add_record(app, run);
  add_check_wiring(app, run);
  add_export_audio(app, run);
  add_gait(app, run);
  add_annotate(app, run);
  add_gait_events(app, run);
  add_export(app, run);
  add_compare(app, run);
  add_evaluate(app, run);
  add_lsl(app, run);
  add_stream(app, run);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);  // CLI11's own status: 0 for --help and --version
  }
  return run_selected(run);
}
