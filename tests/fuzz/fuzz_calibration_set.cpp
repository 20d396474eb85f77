// libFuzzer target: HDF5 calibration set -> metrack::io::read_calibration_set
// (io/session_h5/calibration_set.h), which `metrack calibrate --set` reads.
// The input is written to a per-process temporary file.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>

#include <hdf5.h>

#include "core/error.h"
#include "io/session_h5/calibration_set.h"
#include "tests/fuzz/fuzz_common.h"

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("calibration-set.h5").write(data, size);
  try {
    const metrack::io::CalibrationSet set = metrack::io::read_calibration_set(path);
    // What retraining relies on: every pair's series agree in length.
    for (const auto& rec : set.recordings)
      for (const auto& p : rec.pairs)
        if (p.ratio.size() != p.time_s.size() || p.valid.size() != p.time_s.size() ||
            p.reference_m.size() != p.time_s.size()) {
          std::fprintf(stderr, "fuzz: %s read with series of unequal length\n", p.name.c_str());
          __builtin_trap();
        }
    (void)metrack::io::is_calibration_set(path);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  // Every HDF5 object the reader opened must be closed (see fuzz_session.cpp).
  const ssize_t open_ids = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open_ids != 0) {
    std::fprintf(stderr, "fuzz: %zd HDF5 objects left open after read_calibration_set\n", open_ids);
    __builtin_trap();
  }
  return 0;
}
