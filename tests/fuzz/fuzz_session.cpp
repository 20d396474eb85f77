// libFuzzer target: HDF5 session file -> metrack::io::SessionReader
// (io/session_h5/session_reader.h): open, read_all(), read_events(),
// read_reference_distances() and, with raw samples, read_raw(0, 1024, buf).
// The input is written to a per-process temporary file.
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include <hdf5.h>

#include "core/error.h"
#include "io/session_h5/session_reader.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

constexpr std::int64_t kRawFrames = 1024;
// read_raw writes frames * input_channels floats into the caller's buffer; a
// damaged file may claim any channel count. Above this many floats (256 MB)
// the harness reads fewer frames rather than allocate for the claim.
constexpr std::int64_t kMaxRawFloats = std::int64_t{1} << 26;

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  // The reader silences HDF5's error stack inside its own calls; this keeps
  // HDF5 quiet around them too (e.g. H5Fclose in the destructor).
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("session.h5").write(data, size);
  try {
    const metrack::io::SessionReader reader(path);
    const metrack::io::SessionData all = reader.read_all();
    const auto events = reader.read_events();
    const auto reference = reader.read_reference_distances();
    (void)all;
    (void)events;
    (void)reference;
    const auto& layout = reader.layout();
    if (layout.raw && layout.input_channels > 0) {
      const std::int64_t channels = layout.input_channels;
      const std::int64_t frames = std::max<std::int64_t>(1, std::min(kRawFrames, kMaxRawFloats / channels));
      std::vector<float> buf(static_cast<std::size_t>(channels * frames));
      (void)reader.read_raw(0, frames, buf.data());
    }
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  // The reader is gone: every HDF5 object it opened must be closed. A leaked
  // id keeps the file open inside HDF5, which would also hand the next input
  // (same path, rewritten in place) the previous file's cached metadata.
  const ssize_t open_ids = H5Fget_obj_count(H5F_OBJ_ALL, H5F_OBJ_ALL);
  if (open_ids != 0) {
    std::fprintf(stderr, "fuzz: %zd HDF5 objects left open after SessionReader\n", open_ids);
    __builtin_trap();
  }
  return 0;
}
