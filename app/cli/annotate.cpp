// metrack annotate: the command-line twin of the Review workspace's
// annotations (docs/user/formats/annotations.md).
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "core/error.h"
#include "core/plausible_range.h"
#include "io/review/annotations.h"
#include "io/session_h5/session_reader.h"

namespace metrack::app {

void add_annotate(CLI::App& app, Commands& run) {
  namespace range = metrack::range;
  struct State {
    std::string session, text, author;
    double at = std::nan(""), duration = 0.0;
  };
  const auto s = std::make_shared<State>();
  auto* annotate_cmd = app.add_subcommand(
      "annotate",
      "Add a note to a session, or list its notes (kept in SESSION.h5.annotations.json; the "
      "session is never written)");
  annotate_cmd->add_option("--session", s->session, "HDF5 session")->required();
  annotate_cmd->add_option("--at", s->at, "Session time of the note, s")
      ->check(plausible(range::kTimeS));
  annotate_cmd
      ->add_option("--duration", s->duration, "Length of the noted range, s (0: an instant)")
      ->check(zero_or_plausible(range::kDurationS))
      ->capture_default_str();
  annotate_cmd->add_option("--text", s->text, "The note (one line)");
  annotate_cmd->add_option("--author", s->author, "Who adds it (default: $USER)");

  run.add(annotate_cmd, [s]() -> Outcome {
    const io::SessionReader reader(s->session);  // a session, or one message
    if (s->text.empty() && std::isnan(s->at)) {
      const auto notes = io::read_annotations(s->session, reader.created_utc());
      std::printf("%s: %zu annotations (%s)\n", s->session.c_str(), notes.size(),
                  io::annotations_path(s->session).c_str());
      for (const auto& a : notes)
        std::printf("%10.3f s  %8.3f s  %s  [%s, %s]\n", a.onset_s, a.duration_s, a.label.c_str(),
                    a.author.empty() ? "-" : a.author.c_str(), a.created_utc.c_str());
      return Outcome::kOk;
    }
    if (s->text.empty() || std::isnan(s->at))
      throw Error("annotate: give --at and --text (or neither, to list)");
    io::Annotation a;
    a.onset_s = s->at;
    a.duration_s = s->duration;
    a.label = s->text;
    const char* user = std::getenv("USER");
    a.author = !s->author.empty() ? s->author : user ? user : "";
    const auto stored = io::append_annotation(s->session, reader.created_utc(), a);
    std::printf("annotated %s at %.3f s: %s (in %s)\n", s->session.c_str(), stored.onset_s,
                stored.label.c_str(), io::annotations_path(s->session).c_str());
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
