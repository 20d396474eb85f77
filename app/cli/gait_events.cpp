// metrack gait-events: the command-line twin of Review's stride event editing
// (io/review/stride_edits.h, docs/user/formats/stride-edits.md): list, add, delete or move one
// leg's stride event, or undo the last edits. The session is never written; the edits go to
// SESSION.h5.stride-edits.json, and every gait result and export applies them.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/jobs/gait.h"
#include "io/review/stride_edits.h"
#include "io/session_h5/session_reader.h"

namespace metrack::app {

namespace {

struct State {
  std::string session, leg, author;
  double at = std::nan(""), to = std::nan("");
  bool events = false;
  std::size_t count = 1;
};

std::string author_of(const State& s) {
  const char* user = std::getenv("USER");
  return !s.author.empty() ? s.author : user ? user : "";
}

// The events gait analysis uses now (the detector's with the stored edits applied), and the
// one edit checked against them: a delete or move names the nearest event within
// gait::kStrideEditMatchS (stored at that event's exact time), an add or a move's target
// keeps that far from every other event. Throws with the reason otherwise.
io::StoredStrideEdit checked_edit(const State& s, gait::StrideEditKind kind) {
  io::StoredStrideEdit e;
  e.leg = gait::leg_from_string(s.leg);
  e.edit.kind = kind;
  e.edit.time_s = s.at;
  e.edit.to_s = kind == gait::StrideEditKind::kMove ? s.to : 0.0;
  e.author = author_of(s);
  io::GaitOptions g;
  g.session_path = s.session;
  const io::GaitJobResult r = io::run_gait(g);
  gait::check_stride_edit(e.edit, r.from_s, r.to_s);
  const std::vector<double>& ev = r.report.leg(e.leg).event_times_s;
  if (kind != gait::StrideEditKind::kAdd) {
    double best = std::nan("");
    for (double t : ev)
      if (std::abs(t - s.at) <= gait::kStrideEditMatchS &&
          (std::isnan(best) || std::abs(t - s.at) < std::abs(best - s.at)))
        best = t;
    if (std::isnan(best)) {
      double nearest = std::nan("");
      for (double t : ev)
        if (std::isnan(nearest) || std::abs(t - s.at) < std::abs(nearest - s.at)) nearest = t;
      char buf[160];
      std::snprintf(buf, sizeof buf, "no %s stride event within %.3f s of %.3f s", s.leg.c_str(),
                    gait::kStrideEditMatchS, s.at);
      std::string why = buf;
      if (!std::isnan(nearest)) {
        std::snprintf(buf, sizeof buf, " (the nearest is at %.3f s)", nearest);
        why += buf;
      }
      throw Error(s.session + ": " + why + "; `metrack gait-events list --events` shows them");
    }
    e.edit.time_s = best;
  }
  const gait::EditedEvents check = gait::apply_stride_edits(
      ev, std::span(&e.edit, 1), r.from_s, r.to_s, gait::to_string(e.leg));
  if (!check.not_applied.empty()) throw Error(s.session + ": " + check.not_applied.front());
  return e;
}

void print_edit(std::size_t i, const io::StoredStrideEdit& e) {
  char to[48] = "";
  if (e.edit.kind == gait::StrideEditKind::kMove) std::snprintf(to, sizeof to, " -> %.3f s", e.edit.to_s);
  std::printf("%4zu  %-5s  %-6s  %10.3f s%-16s  [%s, %s]\n", i + 1, gait::to_string(e.leg),
              gait::to_string(e.edit.kind), e.edit.time_s, to,
              e.author.empty() ? "-" : e.author.c_str(), e.created_utc.c_str());
}

}  // namespace

void add_gait_events(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  const auto s = std::make_shared<State>();
  auto* cmd = app.add_subcommand(
      "gait-events",
      "List, add, delete or move a leg's stride events by hand (kept in "
      "SESSION.h5.stride-edits.json; the session is never written)");
  cmd->add_option("--session", s->session, "HDF5 session")->required();
  cmd->require_subcommand(1);
  cmd->fallthrough();
  auto* list = cmd->add_subcommand("list", "The edits in the order made (and --events)");
  list->add_flag("--events", s->events, "Also every stride event gait uses now, per leg");
  auto* add = cmd->add_subcommand("add", "Add a stride event of a leg at --at");
  auto* del = cmd->add_subcommand("delete", "Delete the leg's stride event nearest --at");
  auto* move = cmd->add_subcommand("move", "Move the leg's stride event nearest --at to --to");
  for (CLI::App* sub : {add, del, move}) {
    sub->add_option("--leg", s->leg, "left or right")->required();
    sub->add_option("--at", s->at, "Session time of the event (add: of the new one), s")
        ->required()
        ->check(plausible(range::kTimeS));
    sub->add_option("--author", s->author, "Who edits (default: $USER)");
  }
  move->add_option("--to", s->to, "The event's new session time, s")
      ->required()
      ->check(plausible(range::kTimeS));
  auto* undo = cmd->add_subcommand("undo", "Take the last edits back");
  undo->add_option("--count", s->count, "How many (default 1)")->check(CLI::PositiveNumber);

  run.add(list, [s]() -> Outcome {
    const io::SessionReader reader(s->session);  // a session, or one message
    const auto edits = io::read_stride_edits(s->session, reader.created_utc());
    std::printf("%s: %zu stride event edits (%s)\n", s->session.c_str(), edits.size(),
                io::stride_edits_path(s->session).c_str());
    for (std::size_t i = 0; i < edits.size(); ++i) print_edit(i, edits[i]);
    if (!s->events) return Outcome::kOk;
    io::GaitOptions g;
    g.session_path = s->session;
    const io::GaitJobResult r = io::run_gait(g);
    std::printf("%s\n", io::stride_edits_line(r).c_str());
    for (const gait::LegReport& leg : r.report.legs) {
      std::printf("%s: %zu events (%zu detected; %d added, %d deleted, %d moved)\n",
                  gait::to_string(leg.leg), leg.event_times_s.size(),
                  leg.detected_event_times_s.size(), leg.events_added, leg.events_deleted,
                  leg.events_moved);
      for (double t : leg.event_times_s) std::printf("  %.3f\n", t);
    }
    for (const std::string& w : r.report.warnings) std::printf("warning: %s\n", w.c_str());
    return Outcome::kOk;
  });
  const auto edit = [s](gait::StrideEditKind kind) {
    return [s, kind]() -> Outcome {
      const io::SessionReader reader(s->session);
      const io::StoredStrideEdit e = checked_edit(*s, kind);
      const auto [start_s, end_s] = io::session_time_span(reader);
      const auto stored =
          io::append_stride_edits(s->session, reader.created_utc(), {e}, start_s, end_s);
      const auto all = io::read_stride_edits(s->session, reader.created_utc());
      std::printf("%s: ", s->session.c_str());
      print_edit(all.size() - 1, stored.front());
      std::printf("%zu stride event edits in %s\n", all.size(),
                  io::stride_edits_path(s->session).c_str());
      return Outcome::kOk;
    };
  };
  run.add(add, edit(gait::StrideEditKind::kAdd));
  run.add(del, edit(gait::StrideEditKind::kDelete));
  run.add(move, edit(gait::StrideEditKind::kMove));
  run.add(undo, [s]() -> Outcome {
    const io::SessionReader reader(s->session);
    const auto taken = io::remove_last_stride_edits(s->session, reader.created_utc(), s->count);
    if (taken.empty()) {
      std::printf("%s: no stride event edits to undo\n", s->session.c_str());
      return Outcome::kOk;
    }
    const std::size_t left = io::read_stride_edits(s->session, reader.created_utc()).size();
    std::printf("%s: took back %zu stride event edits (%zu kept):\n", s->session.c_str(),
                taken.size(), left);
    for (std::size_t i = 0; i < taken.size(); ++i) print_edit(left + i, taken[i]);
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
