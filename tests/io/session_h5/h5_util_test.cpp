// io/session_h5/h5_util: what the writers' files are made with.
#include <string>

#include <gtest/gtest.h>
#include <hdf5.h>

#include "io/session_h5/h5_util.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using test::TempDir;

// The chunk cache bounds what a long recording keeps in memory: a column
// only appends, so a few chunks per dataset are all it needs. HDF5's default
// (521 chunks or 1 MB per dataset) held ~3 minutes of every per-frame column,
// and H5Fstart_swmr_write reopens open datasets with the file's defaults,
// dropping any per-dataset setting: the bound must survive SWMR's start.
TEST(H5Util, TheChunkCacheStaysSmallOnceSwmrWritingStarts) {
  TempDir dir;
  const std::string path = dir.file("cache.h5");
  const h5::QuietErrors quiet;
  h5::Handle file = h5::create_new_file(path, "a test file", "the test file");
  h5::Column column;
  h5::start_swmr_writing(
      file.get(), path,
      [&] {
        column = h5::Column(file.get(), "x", H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, sizeof(double), {},
                            32, 0, nullptr, path);
      },
      [&] {
        column.close();
        file.close();
      });
  const double row = 1.0;
  for (int i = 0; i < 100; ++i) column.stage(&row, 1);
  column.write_staged(path);
  column.flush(path);

  const hid_t ds = H5Dopen2(file.get(), "x", H5P_DEFAULT);
  ASSERT_GE(ds, 0);
  const hid_t dapl = H5Dget_access_plist(ds);
  size_t slots = 0, bytes = 0;
  double w0 = 0.0;
  ASSERT_GE(H5Pget_chunk_cache(dapl, &slots, &bytes, &w0), 0);
  EXPECT_LE(slots, 11u) << "HDF5's default is 521 chunks per dataset";
  EXPECT_LE(bytes, std::size_t{1} << 20);
  EXPECT_EQ(w0, 1.0) << "a complete chunk is evicted first";
  H5Pclose(dapl);
  H5Dclose(ds);
  column.close();
}

}  // namespace
}  // namespace metrack::io
