// libFuzzer target: HDF5 session file -> every command that reads a session's
// results: `gait` (io::run_gait and its text, JSON and CSV tables), `export
// --csv` (io::export_csv), `export --gait-csv` (the gait table through
// io::write_csv_table), `export --bids` (io::bids_session_input +
// io::export_bids) and the data of `export --report`
// (io::build_clinician_report; its PDF is drawn by Qt in ui/, not here).
// The outputs go into a per-process folder, emptied for every input.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <system_error>
#include <vector>

#include <hdf5.h>

#include "core/error.h"
#include "io/export/bids_export.h"
#include "io/export/clinician_report.h"
#include "io/export/csv_export.h"
#include "io/jobs/gait.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

namespace fs = std::filesystem;

// Where the outputs go: beside the input, removed at exit.
struct OutputDir {
  std::string path;
  explicit OutputDir(const std::string& input) : path(input + ".out") {}
  ~OutputDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  void reset() const {
    std::error_code ec;
    fs::remove_all(path, ec);
    fs::create_directories(path, ec);
  }
};

// Runs one command; bad input must end in a metrack::Error naming the file.
template <typename Command>
void command(const std::string& path, Command&& run) {
  try {
    run();
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("session-exports.h5").write(data, size);
  static const OutputDir out(path);
  out.reset();
  namespace io = metrack::io;

  command(path, [&] {
    io::GaitOptions g;
    g.session_path = path;
    const io::GaitJobResult r = io::run_gait(g);
    (void)io::format_gait_report(r);
    (void)io::gait_report_json(r);
    const io::GaitTable table = io::gait_parameter_table(r);
    io::write_csv_table(out.path + "/gait.csv", table.header, table.rows, {{path}, true});
    (void)io::gait_display_table(r);
    (void)io::gait_stride_events(r);
  });
  command(path, [&] {
    io::CsvExportOptions o;
    o.session_path = path;
    o.out_path = out.path + "/distances.csv";
    o.force = true;
    (void)io::export_csv(o);
  });
  command(path, [&] {
    io::BidsExportOptions o;
    std::vector<std::string> warnings;
    o.sessions.push_back(io::bids_session_input(path, &warnings));
    o.out_dir = out.path + "/bids";
    o.force = true;
    (void)io::export_bids(o);
  });
  command(path, [&] {
    io::ClinicianReportOptions o;
    o.session_path = path;
    (void)io::build_clinician_report(o);
  });
  return 0;
}
