// libFuzzer target: optical reference TSV file -> metrack::io::read_reference_tsv
// (io/reference_tsv.h). The input is written to a per-process temporary file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "io/reference_tsv.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("reference.tsv").write(data, size);
  try {
    const metrack::ReferenceTrack track = metrack::io::read_reference_tsv(path);
    (void)track;
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  return 0;
}
