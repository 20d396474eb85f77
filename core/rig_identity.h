#pragma once
// What identifies a physical rig for a calibration (docs/dev/decisions/0018-rig-identity.md):
// its hardware fields by name, and whether a stored fingerprint names a rig.
// rig_fingerprint() itself is declared in core/rig.h.

#include <string>
#include <vector>

#include "core/rig.h"

namespace metrack {

// The hardware a calibration depends on, as named fields in a fixed order:
// the acquisition constants, every coil's carrier, channels and constant, every
// element's channel, fc, fb, G and S, and the rig_id ({"rig_id", "lab 2"},
// {"coil A0.x output_channel", "0"}, {"element S1.y gain_db", "40"}, ...). Names of
// nodes count; placements, kinds, drive levels and unknown keys do not (they do
// not change what a calibration corrects), and neither do the elements' carrier
// phases: they are what a characterization learnt about the same hardware, and
// only the pose uses them.
struct RigHardwareField {
  std::string name, value;  // value: numbers with 9 significant digits
};
std::vector<RigHardwareField> rig_hardware_fields(const Rig& rig);

// True when `fingerprint` (stored in a calibration or a calibration set) names
// this rig: today's rig_fingerprint(), or the one metrack before 0.5 wrote (which
// also hashed the carrier phases), for the rig with or without its phases.
bool rig_fingerprint_matches(const std::string& fingerprint, const Rig& rig);

}  // namespace metrack
