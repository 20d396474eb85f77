// libFuzzer target: rig.json text -> metrack::io::parse_rig (io/rig_json.h).
// Build and run: packaging/fuzz.sh; replayed by ctest (Fuzz.rig.CorpusAndRegressions).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/rig_json.h"
#include "tests/fuzz/fuzz_common.h"
#include "tests/fuzz/json_mutator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::string origin = "fuzz-rig.json";
  const std::string text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> warnings;
  try {
    const metrack::Rig rig = metrack::io::parse_rig(text, origin, &warnings);
    (void)rig;
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, origin);
  }
  return 0;
}
