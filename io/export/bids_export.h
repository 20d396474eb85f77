#pragma once
// Motion-BIDS export (BIDS 1.9, motion modality; docs/user/formats/exports.md):
// several sessions -> one raw BIDS dataset that the BIDS validator accepts.
//
//   DIR/dataset_description.json, README, participants.tsv, participants.json
//   DIR/sub-<s>/ses-<n>/sub-<s>_ses-<n>_scans.tsv
//   DIR/sub-<s>/ses-<n>/motion/sub-<s>_ses-<n>_task-<t>_tracksys-me_motion.tsv/.json,
//                              ..._tracksys-me_channels.tsv
//                              ..._tracksys-optical_* (where the session has a reference)
//                              sub-<s>_ses-<n>_task-<t>_events.tsv/.json
//
// Time zero of every BIDS file of a session is its first frame (the first row
// of _motion.tsv); metrack's time base (seconds after the first audio sample)
// is that plus the first frame's time_s, which the acq_time in _scans.tsv
// includes.
//
// Files: every session is read and checked, and every file rendered, before
// the folder is touched; then each file goes through an OutputFile
// (io/output_file.h) and all are renamed into place together at the end. A
// damaged session therefore leaves no dataset, not even its folders.
#include <memory>
#include <string>
#include <vector>

#include "io/session_h5/session_types.h"

namespace metrack::io {

// An event to add to a session's _events.tsv (the gait code's strides, ...).
struct BidsEvent {
  double onset_s = 0.0;     // seconds after the session's first sample (SessionEvent::time_s)
  double duration_s = 0.0;  // 0 = an instant
  std::string trial_type;   // free text; tabs and line breaks become spaces
};

// A channel to add to a session's magnetoelectric _motion.tsv (the knee
// angles, io/jobs/gait.h): one value per frame of the session.
struct BidsChannel {
  std::string name;           // column name, unique in the file ("knee_flexion_left")
  std::string type;           // a Motion-BIDS channel type: JNTANG (joint angle), ...
  std::string component;      // "n/a" for a joint angle
  std::string tracked_point;  // "left knee"
  std::string units;          // "deg"
  std::string description;
  std::vector<double> values;  // per frame (SessionData::time_s), NaN = n/a
};

struct BidsSessionInput {
  std::string session_path;
  // BIDS labels (letters and digits only). Empty = derived: subject and task
  // from the session's metadata (bids_label()), session numbered 1, 2, ... per
  // subject in the order of the sessions' start times.
  std::string subject_label;
  std::string session_label;
  std::string task_label;
  std::vector<BidsEvent> extra_events;
  std::vector<BidsChannel> extra_channels;
  // The session read already (read_session_for_export); null = read here.
  std::shared_ptr<const SessionData> data;
};

struct BidsExportOptions {
  std::vector<BidsSessionInput> sessions;
  std::string out_dir;
  // Without force the folder must be new or empty. With force the files of
  // the dataset replace those of the same names; other files stay untouched.
  bool force = false;
  std::string dataset_name;          // dataset_description.json "Name"; empty = "metrack export"
  std::vector<std::string> authors;  // dataset_description.json "Authors" (omitted when empty)
};

struct BidsSessionFiles {
  std::string session_path;
  std::string subject, session, task;  // the labels used
  std::vector<std::string> files;      // written for this session, relative to out_dir
};

struct BidsExportResult {
  std::string out_dir;
  std::vector<BidsSessionFiles> sessions;  // in the order given
  std::vector<std::string> files;          // every file written, relative to out_dir
  std::vector<std::string> warnings;       // sessions not closed cleanly, no start time, ...
};

// Throws metrack::Error naming the file or the label for a damaged or foreign
// session, a label that is not alphanumeric or empty after sanitizing, two
// sessions that would get the same files, a non-empty folder without force.
BidsExportResult export_bids(const BidsExportOptions& options);

// One session as `metrack export --bids` and the studio's Review export it:
// read once (read_session_for_export), with its stride events ("stride
// left"/"stride right", io/jobs/gait.h) where it holds walking, and its
// review annotations (io/review/annotations.h, "annotation: TEXT") as extra
// events. With a static trial (io/jobs/static_trial.h) the knee angles of both
// legs become JNTANG channels in degrees. A session without gait only gets a
// line in `warnings`; a damaged session or annotation sidecar, or a static
// trial of another subject or rig, throws metrack::Error naming the file.
BidsSessionInput bids_session_input(const std::string& session_path,
                                    std::vector<std::string>* warnings = nullptr,
                                    const std::string& static_path = {});

// A BIDS label from free text (docs/user/formats/exports.md#labels): its ASCII letters
// and digits in order, with what they mean kept where a symbol carries it: a decimal
// point between digits becomes "p" ("1.0" -> "1p0"), "/" between letters "p" ("m/s" ->
// "mps"), "%" "pct", "+" "plus"; a word after a separator starts with a capital
// ("treadmill 1.0 m/s" -> "treadmill1p0Mps", "P-01" -> "P01"); everything else is
// dropped. Empty when nothing is left.
std::string bids_label(const std::string& text);

}  // namespace metrack::io
