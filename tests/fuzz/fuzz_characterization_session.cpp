// libFuzzer target: HDF5 characterization session file ->
// metrack::io::CharacterizationSessionReader
// (io/session_h5/characterization_session.h): open, read_all() and
// read_raw(0, up to 1024 frames). The input is written to a per-process
// temporary file.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <hdf5.h>

#include "core/error.h"
#include "io/session_h5/characterization_session.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("characterization.h5").write(data, size);
  try {
    const metrack::io::CharacterizationSessionReader reader(path);
    const metrack::io::CharacterizationSessionData all = reader.read_all();
    (void)all;
    // Two channels per frame, whatever the file claims.
    std::vector<float> buf(2 * 1024);
    (void)reader.read_raw(0, 1024, buf.data());
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  // Every HDF5 object the reader opened must be closed (see fuzz_session.cpp).
  const ssize_t open_ids = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open_ids != 0) {
    std::fprintf(stderr, "fuzz: %zd HDF5 objects left open after CharacterizationSessionReader\n",
                 open_ids);
    __builtin_trap();
  }
  return 0;
}
