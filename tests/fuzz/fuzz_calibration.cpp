// libFuzzer target: calibration JSON text -> metrack::io::parse_calibration
// (io/calibration_json.h), then calibration_for_rig against the simulator's
// default rig.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/sim/hardware.h"
#include "io/calibration_json.h"
#include "tests/fuzz/fuzz_common.h"
#include "tests/fuzz/json_mutator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string origin = "fuzz-calibration.json";
  static const std::string rig_origin = "fuzz-default-rig.json";
  static const metrack::Rig rig = metrack::sim::default_rig();
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const metrack::io::CalibrationFile file = metrack::io::parse_calibration(text, origin);
    std::vector<std::string> uncalibrated;
    const auto per_pair = metrack::io::calibration_for_rig(file, origin, rig, rig_origin, &uncalibrated);
    (void)per_pair;
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, origin);
  }
  return 0;
}
