// Other readers of the session file (DESIGN 5: "readable by h5py/HDFView"):
// h5dump from hdf5-tools and h5py read what SessionWriter wrote, with the
// layout docs/user/formats/session-format.md documents.
#include <sys/wait.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <string>

#include <gtest/gtest.h>

#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using namespace metrack::test::session;
using test::TempDir;

constexpr std::int64_t kFrames = 150;

std::string slurp(const std::string& path) {
  std::ifstream in(path);
  return {std::istreambuf_iterator<char>(in), {}};
}

// Runs `command` through the shell with stdout and stderr in `out`.
int run(const std::string& command, const std::string& out) {
  const int status = std::system((command + " > '" + out + "' 2>&1").c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string g17(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

class SessionTools : public ::testing::Test {
 protected:
  void SetUp() override {
    path_ = dir_.file("tools.h5");
    const SessionLayout layout = test_layout();
    SessionWriter w(path_, layout, test_metadata());
    for (std::int64_t i = 0; i < kFrames; ++i) {
      const auto raw = raw_block(i * 512, 512, 16);
      w.append_raw(raw.data(), 512);
      w.append_frame(make_frame(layout, i).record());
    }
    w.add_event(1.25, "heel strike");
    ASSERT_TRUE(w.close("user stop"));
  }
  TempDir dir_;
  std::string path_;
};

TEST_F(SessionTools, H5dumpReadsHeaderAndData) {
  const std::string h5dump = METRACK_H5DUMP;
  ASSERT_EQ(h5dump.find("NOTFOUND"), std::string::npos) << "h5dump missing: install hdf5-tools";
  const std::string out = dir_.file("h5dump.txt");
  ASSERT_EQ(run(h5dump + " -H '" + path_ + "'", out), 0) << slurp(out);
  const std::string header = slurp(out);
  for (const char* needle :
       {"DATASET \"field_matrix\"", "( 150, 6, 3, 3 ) / ( H5S_UNLIMITED, 6, 3, 3 )",
        "DATASET \"coil_current_a\"", "( 150, 6, 2 )", "DATASET \"samples\"",
        "( 76800, 16 ) / ( H5S_UNLIMITED, 16 )", "GROUP \"metadata\"", "ATTRIBUTE \"end_reason\"",
        "DATASET \"reference_distance_m\"", "DATASET \"label\""}) {
    EXPECT_NE(header.find(needle), std::string::npos) << needle << "\n" << header;
  }
  // Data too: decompression and checksums work for other HDF5 readers.
  ASSERT_EQ(run(h5dump + " -a /format -a /end_reason -d /events/label '" + path_ + "'", out), 0)
      << slurp(out);
  const std::string data = slurp(out);
  EXPECT_NE(data.find("\"metrack-session/1\""), std::string::npos) << data;
  EXPECT_NE(data.find("\"user stop\""), std::string::npos) << data;
  EXPECT_NE(data.find("\"heel strike\""), std::string::npos) << data;
}

TEST_F(SessionTools, H5pyReadsEveryKindOfValue) {
  const std::string python = METRACK_H5PY_PYTHON;
  ASSERT_FALSE(python.empty()) << "no python3 with h5py found at configure time "
                                  "(install python3-h5py)";
  const std::string script = dir_.file("read.py");
  std::ofstream(script) << R"(import sys, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r')
a = f.attrs
print('format', a['format'])
print('end_reason', a['end_reason'].decode())
print('pairs', ','.join(a['pair_names']))
print('rate', '%.17g' % a['sample_rate_hz'], 'frame', int(a['frame_size']), 'coils', int(a['coil_count']))
print('subject', f['metadata'].attrs['subject'])
print('rig', f['rig_json'].asstr()[()].splitlines()[0])
d = f['frames/distance_m']
print('shape', d.shape, f['frames/field_matrix'].shape, f['raw/samples'].shape)
print('d', '%.17g' % d[10, 2], 'nan', int(np.isnan(d[...]).sum()))
print('fm', '%.17g' % f['frames/field_matrix'][149, 5, 2, 1])
print('cur', '%.17g' % f['frames/coil_current_a'][7, 3, 1])
print('end', int(f['frames/end_sample'][-1]), 'reason', int(f['frames/reason'][7, 0]))
print('raw', '%.9g' % f['raw/samples'][76799, 15])
print('label', f['events/label'][0].decode(), '%.17g' % f['events/time_s'][0])
)";
  const std::string out = dir_.file("h5py.txt");
  ASSERT_EQ(run(python + " '" + script + "' '" + path_ + "'", out), 0) << slurp(out);
  const std::string got = slurp(out);

  const SessionLayout layout = test_layout();
  std::int64_t nan_count = 0;
  for (std::int64_t i = 0; i < kFrames; ++i) {
    for (const double x : make_frame(layout, i).distance) nan_count += std::isnan(x);
  }
  char raw[40];
  std::snprintf(raw, sizeof raw, "%.9g", raw_value(76799, 15));
  const std::string want =
      "format metrack-session/1\n"
      "end_reason user stop\n"
      "pairs A0-S0,A0-S1,A0-S2,A1-S0,A1-S1,A1-S2\n"
      "rate 48000 frame 512 coils 6\n"
      "subject subject-07\n"
      "rig {\"format\": \"metrack-rig/1\", \"sample_rate_hz\": 48000, \"frame_size\": 512,\n"
      "shape (150, 6) (150, 6, 3, 3) (76800, 16)\n"
      "d " +
      g17(make_frame(layout, 10).distance[2]) + " nan " + std::to_string(nan_count) +
      "\n"
      "fm " +
      g17(make_frame(layout, 149).field[9 * 5 + 3 * 2 + 1]) +
      "\n"
      "cur " +
      g17(make_frame(layout, 7).current[3].imag()) +
      "\n"
      "end " +
      std::to_string(make_frame(layout, 149).end_sample) + " reason " +
      std::to_string(make_frame(layout, 7).reason[0]) +
      "\n"
      "raw " +
      raw +
      "\n"
      "label heel strike 1.25\n";
  EXPECT_EQ(got, want);
}

}  // namespace
}  // namespace metrack::io
