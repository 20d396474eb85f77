#pragma once
// Annotations added while reviewing a session (docs/user/formats/annotations.md): "freezing of
// gait", "subject stumbled", a range that a clinician should look at. They never
// touch the recording: they live in a sidecar file beside it,
//
//   walk.h5  ->  walk.h5.annotations.json      (docs/user/formats/annotations.md)
//
// format "metrack-annotations/1": the session it belongs to (its file name and
// the created_utc the writer stamped into it) and the annotations in the order
// they were made. The store is append-only: adding one rewrites the sidecar
// through an OutputFile (a temporary name, then a rename) with every earlier
// annotation unchanged and the new one at the end, so a crash leaves the old
// sidecar or the new one, never half of one. An append holds an exclusive
// flock on ".NAME.lock" beside the sidecar from reading it to the rename, so
// concurrent appends (processes or threads) all arrive. A sidecar that is not
// a regular file, or is over 16 MB, is refused by name (io/input_file.h). A sidecar that belongs to another
// recording (a session copied over another's name) is refused by name instead
// of being mixed into it.
#include <string>
#include <vector>

namespace metrack::io {

struct Annotation {
  double onset_s = 0.0;     // session time (seconds after the first sample)
  double duration_s = 0.0;  // 0 = an instant
  std::string label;        // one line of text (line breaks and tabs become spaces)
  std::string author;       // who added it (may be empty)
  std::string created_utc;  // when (ISO-8601), filled in by append_annotation when empty
  bool operator==(const Annotation&) const = default;
};

// The sidecar's path for a session file.
std::string annotations_path(const std::string& session_path);

// The annotations of a session, oldest first; empty when it has no sidecar.
// `session_created_utc` is the session's created_utc (SessionReader): a
// sidecar written for another recording throws metrack::Error naming both, as
// does a damaged sidecar (naming the file and the key).
std::vector<Annotation> read_annotations(const std::string& session_path,
                                         const std::string& session_created_utc);

// Appends one annotation; returns it as stored (label cleaned, created_utc
// set). Throws metrack::Error (naming the file) for an empty label, a time
// that is not a finite number >= 0, a negative or non-finite duration, a
// sidecar of another recording or one that cannot be written; the sidecar is
// then as it was.
Annotation append_annotation(const std::string& session_path,
                             const std::string& session_created_utc, Annotation annotation);

}  // namespace metrack::io
