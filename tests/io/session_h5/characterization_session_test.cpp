// The characterization session (io/session_h5/characterization_session.h,
// docs/user/formats/characterization-session-format.md): setup, raw samples and results
// round trip exactly; an existing file is never replaced; foreign, non-HDF5,
// truncated and inconsistent files are refused by name; a writer killed with
// SIGKILL after a flush leaves every flushed frame readable (also by h5py);
// h5py reads the documented layout.
#include <hdf5.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.h"
#include "io/session_h5/characterization_session.h"
#include "io/session_h5/session_reader.h"
#include "io/session_h5/session_writer.h"
#include "tests/io/session_h5/session_test_data.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

using test::error_message;
using test::TempDir;

// Sample value of frame n, channel c: distinct everywhere, exact in float.
float sample(std::int64_t n, int c) {
  return static_cast<float>(std::sin(0.001 * static_cast<double>(n) + 1.7 * c) * 0.5 +
                            1e-6 * static_cast<double>(n % 1000));
}

std::vector<float> samples(std::int64_t first, std::int64_t count) {
  std::vector<float> v(static_cast<std::size_t>(2 * count));
  for (std::int64_t i = 0; i < count; ++i) {
    v[static_cast<std::size_t>(2 * i)] = sample(first + i, 0);
    v[static_cast<std::size_t>(2 * i + 1)] = sample(first + i, 1);
  }
  return v;
}

CharacterizationSetup test_setup() {
  CharacterizationSetup s;
  s.element = "new sensor 7 (Ü)";
  s.source = "bench (sim, S1-Y, seed 3)";
  s.sample_rate_hz = 48000.0;
  s.reference_sensitivity_v_per_t = 20000.5;
  s.sensor_full_scale_v = 0.775;
  s.reference_full_scale_v = 2.5;
  s.coil_t_per_a = 1.234e-4;
  s.driver_a_per_v = 0.1;
  s.noise_low_hz = 6100.0;
  s.noise_high_hz = 8900.0;
  s.noise_rms_v = 0.3;
  s.fade_s = 0.07;
  s.operator_name = "ann";
  s.notes = "line 1\nline \"2\"";
  s.start_utc = "2026-12-16T10:00:00.123Z";
  s.carriers_hz = {7425.0, 7475.5};
  return s;
}

// A transfer estimate of B bins whose every value is distinct.
dsp::TransferEstimate test_transfer(std::size_t bins) {
  dsp::TransferEstimate t;
  t.sample_rate_hz = 48000.0;
  t.bin_hz = 0.25;
  t.segments = 7;
  for (std::size_t k = 0; k < bins; ++k) {
    const double x = static_cast<double>(k);
    t.frequency_hz.push_back(0.25 * x);
    t.h_v_per_t.emplace_back(1e5 * std::cos(x), -3e4 * std::sin(0.5 * x));
    t.asd_ratio_v_per_t.push_back(1e5 + x / 3.0);
    t.coherence.push_back(1.0 / (1.0 + x));
    t.asd_y_v_per_rthz.push_back(1e-7 * (x + 1.0 / 7.0));
    t.asd_v_t_per_rthz.push_back(1e-12 * (x + 1.0 / 9.0));
  }
  return t;
}

const std::string kFitJson =
    R"({"format": "metrack-characterization/1", "center_frequency_hz": 7665.99})";

void expect_setup_eq(const CharacterizationSetup& a, const CharacterizationSetup& b) {
  EXPECT_EQ(a.element, b.element);
  EXPECT_EQ(a.source, b.source);
  EXPECT_EQ(a.sample_rate_hz, b.sample_rate_hz);
  EXPECT_EQ(a.reference_sensitivity_v_per_t, b.reference_sensitivity_v_per_t);
  EXPECT_EQ(a.sensor_full_scale_v, b.sensor_full_scale_v);
  EXPECT_EQ(a.reference_full_scale_v, b.reference_full_scale_v);
  EXPECT_EQ(a.coil_t_per_a, b.coil_t_per_a);
  EXPECT_EQ(a.driver_a_per_v, b.driver_a_per_v);
  EXPECT_EQ(a.noise_low_hz, b.noise_low_hz);
  EXPECT_EQ(a.noise_high_hz, b.noise_high_hz);
  EXPECT_EQ(a.noise_rms_v, b.noise_rms_v);
  EXPECT_EQ(a.fade_s, b.fade_s);
  EXPECT_EQ(a.operator_name, b.operator_name);
  EXPECT_EQ(a.notes, b.notes);
  EXPECT_EQ(a.start_utc, b.start_utc);
  EXPECT_EQ(a.carriers_hz, b.carriers_hz);
}

// Writes a finished session of `frames` frames in uneven blocks, with a
// flush in the middle; returns the transfer stored.
dsp::TransferEstimate write_finished(const std::string& path, std::int64_t frames,
                                     std::size_t bins) {
  CharacterizationSessionWriter w(path, test_setup());
  std::int64_t done = 0;
  for (std::int64_t block : {1000, 7777, 3, 12000}) {
    block = std::min(block, frames - done);
    const auto v = samples(done, block);
    w.append(v.data(), static_cast<std::size_t>(block));
    done += block;
    if (done == 8777) w.flush();
  }
  const auto rest = samples(done, frames - done);
  w.append(rest.data(), static_cast<std::size_t>(frames - done));
  EXPECT_EQ(w.frames(), frames);
  const auto t = test_transfer(bins);
  w.finish(t, kFitJson, "characterized");
  EXPECT_FALSE(w.is_open());
  return t;
}

TEST(CharacterizationSession, RoundTripsSetupRawAndResultsExactly) {
  TempDir dir;
  const std::string path = dir.file("c.h5");
  constexpr std::int64_t kFrames = 30011;
  const auto t = write_finished(path, kFrames, 1001);

  const CharacterizationSessionReader r(path);
  expect_setup_eq(r.setup(), test_setup());
  EXPECT_EQ(r.frames(), kFrames);
  EXPECT_EQ(r.end_reason(), "characterized");
  EXPECT_FALSE(r.recovered());
  EXPECT_TRUE(r.has_results());
  EXPECT_FALSE(r.created_utc().empty());
  EXPECT_FALSE(r.closed_utc().empty());

  std::vector<float> got(2 * kFrames);
  ASSERT_EQ(r.read_raw(0, kFrames + 50, got.data()), kFrames);
  const auto want = samples(0, kFrames);
  EXPECT_EQ(std::memcmp(got.data(), want.data(), want.size() * sizeof(float)), 0);
  std::vector<float> tail(20);
  EXPECT_EQ(r.read_raw(kFrames - 3, 10, tail.data()), 3);
  EXPECT_EQ(tail[5], sample(kFrames - 1, 1));
  EXPECT_EQ(r.read_raw(kFrames, 10, tail.data()), 0);

  const CharacterizationSessionData d = r.read_all();
  expect_setup_eq(d.setup, test_setup());
  EXPECT_EQ(d.frames, kFrames);
  EXPECT_EQ(d.end_reason, "characterized");
  ASSERT_TRUE(d.has_results);
  EXPECT_EQ(d.fit_json, kFitJson);
  EXPECT_EQ(d.transfer.sample_rate_hz, t.sample_rate_hz);
  EXPECT_EQ(d.transfer.bin_hz, t.bin_hz);
  EXPECT_EQ(d.transfer.segments, t.segments);
  EXPECT_EQ(d.transfer.frequency_hz, t.frequency_hz);
  EXPECT_EQ(d.transfer.h_v_per_t, t.h_v_per_t);
  EXPECT_EQ(d.transfer.asd_ratio_v_per_t, t.asd_ratio_v_per_t);
  EXPECT_EQ(d.transfer.coherence, t.coherence);
  EXPECT_EQ(d.transfer.asd_y_v_per_rthz, t.asd_y_v_per_rthz);
  EXPECT_EQ(d.transfer.asd_v_t_per_rthz, t.asd_v_t_per_rthz);
  EXPECT_TRUE(is_characterization_session(path));
}

TEST(CharacterizationSession, ClosedWithoutResultsOrNeverClosedByTheCaller) {
  TempDir dir;
  const std::string cancelled = dir.file("cancelled.h5"), dropped = dir.file("dropped.h5");
  {
    CharacterizationSessionWriter w(cancelled, test_setup());
    const auto v = samples(0, 5000);
    w.append(v.data(), 5000);
    w.close("cancelled");
    w.close("twice");  // idempotent
    EXPECT_THROW(w.append(v.data(), 1), Error);
  }
  {
    CharacterizationSessionWriter w(dropped, test_setup());
    const auto v = samples(0, 100);
    w.append(v.data(), 100);
  }
  const CharacterizationSessionReader a(cancelled);
  EXPECT_EQ(a.end_reason(), "cancelled");
  EXPECT_EQ(a.frames(), 5000);
  EXPECT_FALSE(a.has_results());
  EXPECT_FALSE(a.read_all().has_results);
  const CharacterizationSessionReader b(dropped);
  EXPECT_EQ(b.end_reason(), "not finished");
  EXPECT_EQ(b.frames(), 100);
}

TEST(CharacterizationSession, RefusesResultsOfUnequalLengthAndKeepsTheWriterOpen) {
  TempDir dir;
  CharacterizationSessionWriter w(dir.file("c.h5"), test_setup());
  auto t = test_transfer(100);
  t.coherence.pop_back();
  EXPECT_NE(error_message([&] { w.finish(t, kFitJson, "x"); }).find("unequal"), std::string::npos);
  EXPECT_TRUE(w.is_open());
  EXPECT_NE(error_message([&] { w.finish(test_transfer(100), "", "x"); }).find("fit_json"),
            std::string::npos);
  w.close("cancelled");
}

TEST(CharacterizationSession, NeverReplacesAnExistingFile) {
  TempDir dir;
  const std::string path = dir.file("c.h5");
  std::ofstream(path) << "precious";
  const std::string msg =
      error_message([&] { CharacterizationSessionWriter w(path, test_setup()); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("exists"), std::string::npos) << msg;
  std::ifstream in(path);
  std::string content;
  in >> content;
  EXPECT_EQ(content, "precious");
}

TEST(CharacterizationSession, RefusesANaNInTheSetup) {
  TempDir dir;
  const std::string path = dir.file("c.h5");
  CharacterizationSetup s = test_setup();
  s.noise_rms_v = std::numeric_limits<double>::quiet_NaN();
  const std::string msg = error_message([&] { CharacterizationSessionWriter w(path, s); });
  EXPECT_NE(msg.find("noise_rms_v"), std::string::npos) << msg;
  EXPECT_FALSE(std::filesystem::exists(path));
}

// ---- files that are not (intact) characterization sessions ---------------

class CharacterizationSessionRefuses : public ::testing::Test {
 protected:
  std::string refused(const std::string& path) {
    std::string msg = error_message([&] { CharacterizationSessionReader r(path); });
    EXPECT_FALSE(msg.empty()) << path << " was read";
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    return msg;
  }
  // A finished session, then changed with the HDF5 C API.
  std::string tampered(const std::string& name, const std::function<void(hid_t)>& change) {
    const std::string path = dir_.file(name);
    write_finished(path, 20000, 101);
    const hid_t f = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    EXPECT_GE(f, 0);
    change(f);
    H5Fclose(f);
    return path;
  }
  TempDir dir_;
};

TEST_F(CharacterizationSessionRefuses, AFileThatIsNotHdf5) {
  const std::string path = dir_.file("notes.h5");
  std::ofstream(path) << "not hdf5 at all, but long enough to be looked at.............";
  EXPECT_NE(refused(path).find("not an HDF5 file"), std::string::npos);
  EXPECT_FALSE(is_characterization_session(path));
}

TEST_F(CharacterizationSessionRefuses, AForeignHdf5File) {
  const std::string path = dir_.file("foreign.h5");
  const hid_t f = H5Fcreate(path.c_str(), H5F_ACC_EXCL, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  H5Fclose(f);
  EXPECT_NE(refused(path).find("not a metrack characterization session (format attribute missing)"),
            std::string::npos);
  EXPECT_FALSE(is_characterization_session(path));
}

TEST_F(CharacterizationSessionRefuses, AnAcquisitionSession) {
  const std::string path = dir_.file("walk.h5");
  {
    SessionWriter w(path, test::session::test_layout(), {});
    w.close("user stop");
  }
  EXPECT_NE(refused(path).find("an acquisition session"), std::string::npos);
  EXPECT_FALSE(is_characterization_session(path));
}

TEST_F(CharacterizationSessionRefuses, ATruncatedFile) {
  const std::string path = dir_.file("c.h5");
  write_finished(path, 30000, 1001);
  std::filesystem::resize_file(path, std::filesystem::file_size(path) / 2);
  EXPECT_NE(refused(path).find("truncated or damaged"), std::string::npos);
}

TEST_F(CharacterizationSessionRefuses, RawSamplesOfAnotherType) {
  const std::string path = tampered("float64.h5", [](hid_t f) {
    H5Ldelete(f, "/raw/samples", H5P_DEFAULT);
    const hsize_t dims[2] = {10, 2};
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t ds =
        H5Dcreate2(f, "/raw/samples", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(ds);
    H5Sclose(space);
  });
  const std::string msg = refused(path);
  EXPECT_NE(msg.find("/raw/samples is stored as float64"), std::string::npos) << msg;
}

TEST_F(CharacterizationSessionRefuses, ANaNSetupAttribute) {
  const std::string path = tampered("nan.h5", [](hid_t f) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const hid_t a = H5Aopen(f, "noise_rms_v", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, &nan);
    H5Aclose(a);
  });
  const std::string msg = refused(path);
  EXPECT_NE(msg.find("noise_rms_v is NaN"), std::string::npos) << msg;
}

TEST_F(CharacterizationSessionRefuses, AFrameCountThatIsNotTheSamples) {
  const std::string path = tampered("frames.h5", [](hid_t f) {
    const std::int64_t frames = 19999;
    const hid_t a = H5Aopen(f, "frames", H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_INT64, &frames);
    H5Aclose(a);
  });
  const std::string msg = refused(path);
  EXPECT_NE(msg.find("/raw/samples has 20000 frames"), std::string::npos) << msg;
}

TEST_F(CharacterizationSessionRefuses, ResultsOfUnequalLength) {
  const std::string path = tampered("short.h5", [](hid_t f) {
    const hid_t ds = H5Dopen2(f, "/results/coherence", H5P_DEFAULT);
    const hsize_t n = 100;
    H5Dset_extent(ds, &n);
    H5Dclose(ds);
  });
  const std::string msg = refused(path);
  EXPECT_NE(msg.find("/results/coherence"), std::string::npos) << msg;
}

TEST_F(CharacterizationSessionRefuses, ResultsFromMoreSamplesThanTheFileHolds) {
  const std::string path = dir_.file("few.h5");
  {
    CharacterizationSessionWriter w(path, test_setup());
    const auto v = samples(0, 1000);
    w.append(v.data(), 1000);
    w.finish(test_transfer(2001), kFitJson, "characterized");  // needs 4000 samples
  }
  const std::string msg = refused(path);
  EXPECT_NE(msg.find("/results/frequency_hz has 2001 bins"), std::string::npos) << msg;
}

// ---- crash safety ---------------------------------------------------------

// A child process writes, flushes, reports the frames flushed on a pipe,
// appends more without flushing and waits to be killed.
struct KilledWriter {
  std::int64_t flushed = 0;
  bool killed = false;
};

KilledWriter write_and_kill(const std::string& path, std::int64_t flush_at, std::int64_t more) {
  int fds[2];
  if (::pipe(fds) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::close(fds[0]);
    try {
      auto* w = new CharacterizationSessionWriter(path, test_setup());  // never destroyed
      const auto v = samples(0, flush_at);
      for (std::int64_t done = 0; done < flush_at; done += 4000) {
        const std::int64_t n = std::min<std::int64_t>(4000, flush_at - done);
        w->append(v.data() + 2 * done, static_cast<std::size_t>(n));
      }
      w->flush();
      const std::string line = std::to_string(w->frames_flushed()) + "\n";
      if (::write(fds[1], line.data(), line.size()) < 0) ::_exit(2);
      // Unflushed: whole chunks reach HDF5's cache, none is flushed.
      const auto u = samples(flush_at, more);
      w->append(u.data(), static_cast<std::size_t>(more));
      if (::write(fds[1], "appended\n", 9) < 0) ::_exit(2);
      while (true) ::pause();
    } catch (...) {
      ::_exit(3);
    }
  }
  ::close(fds[1]);
  KilledWriter k;
  std::string got;
  char buf[256];
  while (got.find("appended\n") == std::string::npos) {
    const ssize_t n = ::read(fds[0], buf, sizeof buf);
    if (n <= 0) break;
    got.append(buf, static_cast<std::size_t>(n));
  }
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ::close(fds[0]);
  k.killed = WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
  std::istringstream(got) >> k.flushed;
  return k;
}

TEST(CharacterizationSessionCrash, SigkillAfterFlushKeepsEveryFlushedFrame) {
  TempDir dir;
  const std::string path = dir.file("killed.h5");
  constexpr std::int64_t kFlushAt = 24007, kMore = 20000;
  const KilledWriter k = write_and_kill(path, kFlushAt, kMore);
  ASSERT_TRUE(k.killed) << "the child writer died before it was killed";
  ASSERT_EQ(k.flushed, kFlushAt);

  const CharacterizationSessionReader r(path);
  EXPECT_TRUE(r.recovered());
  EXPECT_EQ(r.end_reason(), "");
  EXPECT_FALSE(r.has_results());
  expect_setup_eq(r.setup(), test_setup());
  ASSERT_GE(r.frames(), kFlushAt);
  ASSERT_LE(r.frames(), kFlushAt + kMore);
  std::vector<float> got(static_cast<std::size_t>(2 * r.frames()));
  ASSERT_EQ(r.read_raw(0, r.frames(), got.data()), r.frames());
  const auto want = samples(0, r.frames());
  EXPECT_EQ(std::memcmp(got.data(), want.data(), want.size() * sizeof(float)), 0);
  EXPECT_TRUE(is_characterization_session(path));

  // h5py (SWMR read: the writer never cleared the status flag).
  const std::string python = METRACK_H5PY_PYTHON;
  ASSERT_FALSE(python.empty()) << "no python3 with h5py found at configure time "
                                  "(install python3-h5py)";
  const std::string out = dir.file("h5py.txt");
  const std::string cmd = python +
                          " -c \"import sys, h5py; f = h5py.File(sys.argv[1], 'r', swmr=True); "
                          "s = f['raw/samples']; print(s.shape[0], s.shape[1], '%.9g' % s[" +
                          std::to_string(kFlushAt - 1) + ", 1], repr(f.attrs['end_reason']), " +
                          "int(f.attrs['frames']))\" '" + path + "' > '" + out + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(out).rdbuf();
  std::stringstream text;
  text << std::ifstream(out).rdbuf();
  char v[40];
  std::snprintf(v, sizeof v, "%.9g", static_cast<double>(sample(kFlushAt - 1, 1)));
  EXPECT_EQ(text.str(), std::to_string(r.frames()) + " 2 " + v + " b'' -1\n");
}

// ---- other readers ----------------------------------------------------------

TEST(CharacterizationSessionTools, H5pyReadsTheDocumentedLayout) {
  const std::string python = METRACK_H5PY_PYTHON;
  ASSERT_FALSE(python.empty()) << "no python3 with h5py found at configure time "
                                  "(install python3-h5py)";
  TempDir dir;
  const std::string path = dir.file("c.h5");
  constexpr std::int64_t kFrames = 20000;
  const auto t = write_finished(path, kFrames, 513);
  const std::string out = dir.file("h5py.txt");
  // As docs/user/formats/characterization-session-format.md shows it.
  const std::string script = R"(
import sys, json, h5py, numpy as np
f = h5py.File(sys.argv[1], 'r')
a = f.attrs
print(a['format'], '|', a['element'], '|', a['operator'], '|', a['source'], '|', a['start_utc'])
print(a['end_reason'].decode(), int(a['frames']), a['software_version'] != '', a['created_utc'] != '')
print(' '.join('%.17g' % a[k] for k in ['sample_rate_hz', 'reference_sensitivity_v_per_t', 'sensor_full_scale_v', 'reference_full_scale_v', 'coil_t_per_a', 'driver_a_per_v', 'noise_low_hz', 'noise_high_hz', 'noise_rms_v', 'fade_s']))
setup = json.loads(f['setup_json'][()])
print(setup['element'], setup['notes'].replace('\n', '/'), setup['carriers_hz'])
raw = f['raw/samples']
print(raw.shape, raw.dtype, list(raw.attrs['channels']), '%.9g %.9g' % (raw[12345, 0], raw[12345, 1]))
r = f['results']
print(int(r.attrs['segments']), '%.17g %.17g' % (r.attrs['bin_hz'], r.attrs['sample_rate_hz']))
for n in ['frequency_hz', 'asd_me_v_per_rthz', 'asd_reference_t_per_rthz', 'h_v_per_t', 'asd_ratio_v_per_t', 'coherence']:
    print(n, r[n].shape, r[n].dtype)
h = r['h_v_per_t'][:, 0] + 1j * r['h_v_per_t'][:, 1]
print('%.17g %.17g %.17g %.17g' % (h[5].real, h[5].imag, r['coherence'][7], r['asd_reference_t_per_rthz'][9]))
fit = json.loads(r['fit_json'][()].tobytes().decode())
print(fit['format'], '%.17g' % fit['center_frequency_hz'])
)";
  const std::string script_path = dir.file("read.py");
  std::ofstream(script_path) << script;
  const std::string cmd = python + " '" + script_path + "' '" + path + "' > '" + out + "' 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << std::ifstream(out).rdbuf();
  std::stringstream got;
  got << std::ifstream(out).rdbuf();

  const CharacterizationSetup s = test_setup();
  char buf[512];
  std::string want = std::string(kCharacterizationSessionFormat) + " | " + s.element + " | " +
                     s.operator_name + " | " + s.source + " | " + s.start_utc + "\n";
  want += "characterized " + std::to_string(kFrames) + " True True\n";
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g %.17g\n",
                s.sample_rate_hz, s.reference_sensitivity_v_per_t, s.sensor_full_scale_v,
                s.reference_full_scale_v, s.coil_t_per_a, s.driver_a_per_v, s.noise_low_hz,
                s.noise_high_hz, s.noise_rms_v, s.fade_s);
  want += buf;
  want += s.element + " line 1/line \"2\" [7425.0, 7475.5]\n";
  std::snprintf(buf, sizeof buf, "(%lld, 2) float32 ['ME element', 'reference'] %.9g %.9g\n",
                static_cast<long long>(kFrames), static_cast<double>(sample(12345, 0)),
                static_cast<double>(sample(12345, 1)));
  want += buf;
  std::snprintf(buf, sizeof buf, "%zu %.17g %.17g\n", t.segments, t.bin_hz, t.sample_rate_hz);
  want += buf;
  for (const char* n : {"frequency_hz", "asd_me_v_per_rthz", "asd_reference_t_per_rthz"})
    want += std::string(n) + " (513,) float64\n";
  want += "h_v_per_t (513, 2) float64\n";
  for (const char* n : {"asd_ratio_v_per_t", "coherence"})
    want += std::string(n) + " (513,) float64\n";
  std::snprintf(buf, sizeof buf, "%.17g %.17g %.17g %.17g\n", t.h_v_per_t[5].real(),
                t.h_v_per_t[5].imag(), t.coherence[7], t.asd_v_t_per_rthz[9]);
  want += buf;
  want += "metrack-characterization/1 7665.9899999999998\n";
  EXPECT_EQ(got.str(), want);
}

}  // namespace
}  // namespace metrack::io
