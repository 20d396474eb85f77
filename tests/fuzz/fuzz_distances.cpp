// libFuzzer target: distances TSV file -> metrack::io::read_distances_tsv
// (io/distances_tsv.h). The input is written to a per-process temporary file.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.h"
#include "io/distances_tsv.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("distances.tsv").write(data, size);
  try {
    const metrack::io::DistanceTable table = metrack::io::read_distances_tsv(path);
    (void)table;
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  return 0;
}
