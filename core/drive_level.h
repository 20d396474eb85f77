#pragma once
// The drive level against the outputs' full scale (docs/user/real-rig.md, step 2).
#include <string>

#include "core/rig.h"

namespace metrack {

// Whether every actuator's drive fits the interface's outputs: the carrier's
// peak, sqrt(2) x drive_rms_v, must not exceed output_full_scale_v, or the DAC
// clips (harmonics and intermodulation next to the other carriers). Empty
// when it fits, else one message naming the actuator, its coils and outputs,
// the drive and the full scale, and what to change, e.g.
// "actuators[1].drive_rms_v = 1.2 V rms (A1: coils A1.x, A1.y, A1.z on outputs
// 3, 4, 5) is a 1.697 V peak, above output_full_scale_v = 1 V: the output
// would clip; lower drive_rms_v to at most 0.7071 V rms or set
// output_full_scale_v to the interface's full-scale output in volts".
// Not part of validate_rig: a recording made with such a rig can still be
// processed; only what drives the coils (or checks a rig for it) asks.
std::string drive_clipping_problem(const Rig& rig);

}  // namespace metrack
