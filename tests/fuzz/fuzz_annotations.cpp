// libFuzzer target: an annotation sidecar's text -> metrack::io::read_annotations
// (io/review/annotations.h), the reader behind `annotate --list`, Review and the
// clinician report. Build and run: packaging/fuzz.sh; replayed by ctest
// (Fuzz.annotations.CorpusAndRegressions).
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "io/review/annotations.h"
#include "tests/fuzz/fuzz_common.h"
#include "tests/fuzz/json_mutator.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // The sidecar of "<temp>-session.h5" is "<temp>-session.h5.annotations.json".
  static const auto& input = metrack::fuzz::temp_input("session.h5.annotations.json");
  const std::string& sidecar = input.write(data, size);
  const std::string session = sidecar.substr(0, sidecar.size() - std::string(".annotations.json").size());
  try {
    const auto list = metrack::io::read_annotations(session, "2026-01-01T00:00:00Z");
    (void)list;
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, sidecar);
  }
  return 0;
}
