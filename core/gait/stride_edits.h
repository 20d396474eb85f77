#pragma once
// Stride events edited by hand (docs/dev/decisions/0047-stride-event-edits.md): a reviewer
// moves, deletes or adds one leg's stride event where the detector (stride_events.h) missed
// one, found a spurious one or placed one badly. The edits never change the recording: they
// are kept beside it (io/review/stride_edits.h) and applied, in the order they were made, to
// the events the detector finds each time gait is analysed (gait_analysis.h), so every result
// and export uses the edited events and can say how many edits it applied. Core: no I/O.
//
// An edit names an event by its time. A delete or move acts on the event nearest that time
// within `match_s`; none there (the detector's options changed, or another edit already
// removed it) leaves the edit unapplied and says so, never silently. An add or a move's
// target within `match_s` of another event is refused the same way, so that two events
// never sit closer than the tolerance that tells them apart.
#include <span>
#include <string>
#include <vector>

namespace metrack::gait {

enum class StrideEditKind { kAdd, kDelete, kMove };
const char* to_string(StrideEditKind kind);  // "add", "delete", "move"
// "add", "delete", "move"; throws metrack::Error naming the word otherwise.
StrideEditKind stride_edit_kind_from_string(const std::string& word);

// One edit of one leg's events (the leg is where the edit is kept: GaitInput::edits).
struct StrideEdit {
  StrideEditKind kind = StrideEditKind::kAdd;
  double time_s = 0.0;  // add: the new event; delete, move: the event's time (session s)
  double to_s = 0.0;    // move: the event's new time (unused otherwise)
  bool operator==(const StrideEdit&) const = default;
};

// Stride events are at least 0.5 s apart (StrideEventOptions::min_stride_s): 0.1 s tells
// them apart and forgives the few milliseconds by which an event found in a part of the
// session can differ from the same event found in the whole.
inline constexpr double kStrideEditMatchS = 0.1;

// Throws metrack::Error with a message naming the value for a time that is not finite or
// lies outside [start_s, end_s] (the session's first and last frame times).
void check_stride_edit(const StrideEdit& edit, double start_s, double end_s);

struct EditedEvents {
  std::vector<double> time_s;  // ascending
  int added = 0, deleted = 0, moved = 0;
  std::vector<std::string> not_applied;  // one sentence per edit left unapplied
  int applied() const { return added + deleted + moved; }
};

// `detected_s` (ascending) with `edits` applied in order, within the part analysed,
// [start_s, end_s]: an edit whose times lie outside it is skipped (it belongs to another
// part); a move out of the part counts as a delete, one into it as an add. `leg` only
// names the leg in the sentences of not_applied.
EditedEvents apply_stride_edits(std::span<const double> detected_s,
                                std::span<const StrideEdit> edits, double start_s, double end_s,
                                const std::string& leg, double match_s = kStrideEditMatchS);

}  // namespace metrack::gait
