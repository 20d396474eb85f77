#pragma once
// What the subcommands of `metrack` share: how a subcommand registers what
// runs it, how its outcome becomes the exit status, the Ctrl-C stop and the
// progress lines on stderr.
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include <CLI/CLI.hpp>

#include "app/cli_checks.h"
#include "io/jobs/job.h"

namespace metrack::app {

// How a command ended. The exit status follows from it in one place
// (exit_code): 0 ok, 1 failed, 130 interrupted.
enum class Outcome { kOk, kFailed, kInterrupted };

int exit_code(Outcome outcome);

// Prints "metrack: interrupted: NOTE" (or "metrack: interrupted" for an empty
// note) on stderr and returns Outcome::kInterrupted.
Outcome interrupted(const std::string& note);

// What runs a subcommand once its options are parsed. It prints its own
// results; it either returns an Outcome or throws (a metrack::Error or any
// std::exception: one message on stderr, then status 1, or 130 when the
// user interrupted).
using Command = std::function<Outcome()>;

// The subcommands' commands, each with the (sub)command whose parse selects it.
struct Commands {
  // argv[0], for a command that starts Qt (export --report).
  char* program = nullptr;
  std::vector<std::pair<const CLI::App*, Command>> list;
  void add(const CLI::App* sub, Command run) { list.emplace_back(sub, std::move(run)); }
};

// After a successful parse: runs the selected command with the interrupt
// watch running, and returns the exit status (exit_code; an exception is
// printed here). Returns 1 if no registered command was selected.
int run_selected(const Commands& commands);

// Installs the SIGINT/SIGTERM/SIGHUP handler (io/interrupt_signals.h). Call
// once at the start of main(), before any thread starts.
void catch_interrupts();

// True once an interrupting signal arrived.
bool interrupt_requested();

// A job's context: the Ctrl-C stop, and progress "WHAT:  42%" on stderr about
// twice a second.
io::JobContext cli_job(const std::string& what);

// The subcommands, declared on `app` in this order by main().
void add_simulate(CLI::App& app, Commands& run);
void add_process(CLI::App& app, Commands& run);
void add_characterize(CLI::App& app, Commands& run);
void add_calibrate(CLI::App& app, Commands& run);
void add_study(CLI::App& app, Commands& run);
void add_devices(CLI::App& app, Commands& run);
void add_record(CLI::App& app, Commands& run);
void add_export_audio(CLI::App& app, Commands& run);
void add_gait(CLI::App& app, Commands& run);
void add_annotate(CLI::App& app, Commands& run);
void add_gait_events(CLI::App& app, Commands& run);
void add_export(CLI::App& app, Commands& run);
void add_compare(CLI::App& app, Commands& run);
void add_evaluate(CLI::App& app, Commands& run);
void add_check_wiring(CLI::App& app, Commands& run);
void add_lsl(CLI::App& app, Commands& run);
void add_stream(CLI::App& app, Commands& run);

}  // namespace metrack::app
