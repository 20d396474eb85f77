// metrack stream: replays a recorded session to Lab Streaming Layer in real time.
#include <cstdio>
#include <memory>
#include <string>

#include "app/cli/common.h"
#include "app/cli/lsl_options.h"
#include "core/error.h"
#include "io/jobs/lsl_stream.h"

namespace metrack::app {
namespace {

// "1", "1x", "0.5x" -> the speed.
double parse_rate(const std::string& text) {
  std::string t = text;
  if (!t.empty() && (t.back() == 'x' || t.back() == 'X')) t.pop_back();
  std::size_t used = 0;
  double v = 0;
  try {
    v = std::stod(t, &used);
  } catch (const std::exception&) {
    used = 0;
  }
  if (used == 0 || used != t.size() || !(v > 0.0 && v <= 100.0))
    throw Error("--rate is '" + text + "'; give a speed in (0, 100], e.g. 1x or 0.5x");
  return v;
}

}  // namespace

void add_stream(CLI::App& app, Commands& run) {
  const auto opt = std::make_shared<io::StreamSessionOptions>();
  const auto rate_text = std::make_shared<std::string>("1x");
  auto* stream = app.add_subcommand(
      "stream", "Replay a recorded session to Lab Streaming Layer in real time (distances and events streams)");
  stream->add_option("--session", opt->session_path, "HDF5 session to replay")->required();
  stream->add_option("--rate", *rate_text, "Replay speed: 1x real time, 0.5x half speed")->capture_default_str();
  stream->add_option("--lsl-name", opt->names.prefix, "Stream name prefix: PREFIX-distances, PREFIX-events")
      ->capture_default_str();
  stream->add_option("--wait", opt->wait_for_consumer_s,
                     "Seconds to wait for a first consumer of the distances before the replay starts")
      ->check(CLI::Range(0.0, 3600.0))
      ->capture_default_str();
  add_lsl_network_options(stream, opt->network);

  run.add(stream, [opt, rate_text]() -> Outcome {
    opt->rate = parse_rate(*rate_text);
    const io::StreamSessionReport r = io::stream_session(
        *opt, cli_job("stream"), [](const std::vector<lsl::StreamInfo>& streams) {
          for (const lsl::StreamInfo& s : streams)
            std::fprintf(stderr, "stream: serving %s (%s, %d channels, %g Hz) on data port %u\n",
                         s.name.c_str(), s.type.c_str(), s.channel_count, s.nominal_srate_hz,
                         static_cast<unsigned>(s.v4data_port));
        });
    for (const std::string& note : r.notes) std::fprintf(stderr, "metrack: %s\n", note.c_str());
    std::printf("streamed %lld frames and %lld events (%llu dropped)\n", static_cast<long long>(r.frames),
                static_cast<long long>(r.events), static_cast<unsigned long long>(r.dropped));
    if (r.cancelled) return interrupted("stream stopped");
    return Outcome::kOk;
  });
}

}  // namespace metrack::app
