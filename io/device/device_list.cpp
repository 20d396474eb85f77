#include "io/device/device_list.h"

#include <alsa/asoundlib.h>
#include <fcntl.h>
#include <portaudio.h>
#include <unistd.h>
#ifdef METRACK_HAVE_JACK
#include <jack/jack.h>
#endif

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <iomanip>
#include <mutex>
#include <sstream>

#include "core/error.h"

namespace metrack::io {

namespace {

std::mutex& session_mutex() {
  static std::mutex m;
  return m;
}
int session_count = 0;  // guarded by session_mutex()

// ALSA prints a line for every PCM definition it cannot open while PortAudio
// probes (surround71, hdmi, ... on a machine without those cards): harmless
// and alarming. The handler is process-wide; errors that matter come back as
// PortAudio error codes anyway.
void quiet_alsa(const char*, int, const char*, int, const char*, ...) {}
#ifdef METRACK_HAVE_JACK
void quiet_jack(const char*) {}
#endif

bool audio_debug() {
  const char* debug = std::getenv("METRACK_AUDIO_DEBUG");
  return debug != nullptr && std::string(debug) != "0";
}

void install_quiet_handlers() {
  static std::once_flag once;
  std::call_once(once, [] {
    if (audio_debug()) return;
    snd_lib_error_set_handler(quiet_alsa);
#ifdef METRACK_HAVE_JACK
    jack_set_error_function(quiet_jack);
    jack_set_info_function(quiet_jack);
#endif
  });
  // Without a running JACK server, PortAudio's JACK host API would try to
  // start one (jackd with the user's last settings): not what listing devices
  // or opening an ALSA device should do. A user who wants that sets it to 0.
  setenv("JACK_NO_START_SERVER", "1", /*overwrite=*/0);
}

std::mutex& stderr_mutex() {
  static std::mutex m;
  return m;
}
int stderr_depth = 0;      // guarded by stderr_mutex()
int saved_stderr_fd = -1;  // the real stderr while redirected

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool contains_ci(const std::string& haystack, const std::string& needle) {
  return lower(haystack).find(lower(needle)) != std::string::npos;
}

std::string host_api_name(const PaDeviceInfo& d) {
  const PaHostApiInfo* h = Pa_GetHostApiInfo(d.hostApi);
  return h != nullptr && h->name != nullptr ? h->name : "?";
}

int channels_of(const PaDeviceInfo& d, StreamDirection dir) {
  return dir == StreamDirection::kInput ? d.maxInputChannels : d.maxOutputChannels;
}

const char* direction_word(StreamDirection dir) {
  return dir == StreamDirection::kInput ? "input" : "output";
}

// Pa_IsFormatSupported for one direction; empty string = supported.
std::string check_format(int device, const PaDeviceInfo& d, StreamDirection dir, int wanted,
                         const DeviceQuery& q) {
  const int have = channels_of(d, dir);
  if (have <= 0) return std::string("no ") + direction_word(dir) + "s";
  const int channels = wanted > 0 ? wanted : have;
  if (channels > have) {
    std::ostringstream s;
    s << "needs " << channels << " channels, has " << have;
    return s.str();
  }
  PaStreamParameters p{};
  p.device = device;
  p.channelCount = channels;
  p.sampleFormat = paFloat32;
  p.suggestedLatency = q.suggested_latency_s;
  const PaError e = dir == StreamDirection::kInput
                        ? Pa_IsFormatSupported(&p, nullptr, q.sample_rate_hz)
                        : Pa_IsFormatSupported(nullptr, &p, q.sample_rate_hz);
  if (e == paFormatIsSupported) return "";
  return Pa_GetErrorText(e);
}

}  // namespace

QuietStderr::QuietStderr() {
  std::lock_guard lock(stderr_mutex());
  if (stderr_depth++ > 0 || audio_debug()) return;
  std::fflush(stderr);
  const int null_fd = ::open("/dev/null", O_WRONLY | O_CLOEXEC);
  if (null_fd < 0) return;
  saved_stderr_fd = ::fcntl(2, F_DUPFD_CLOEXEC, 3);
  if (saved_stderr_fd >= 0) ::dup2(null_fd, 2);
  ::close(null_fd);
}

QuietStderr::~QuietStderr() {
  std::lock_guard lock(stderr_mutex());
  if (--stderr_depth > 0 || saved_stderr_fd < 0) return;
  std::fflush(stderr);
  ::dup2(saved_stderr_fd, 2);
  ::close(saved_stderr_fd);
  saved_stderr_fd = -1;
}

PortAudioSession::PortAudioSession() {
  std::lock_guard lock(session_mutex());
  if (session_count == 0) {
    install_quiet_handlers();
    const QuietStderr quiet;
    const PaError e = Pa_Initialize();
    if (e != paNoError) throw Error(std::string("portaudio: cannot start: ") + Pa_GetErrorText(e));
  }
  ++session_count;
  owns_ = true;
}

PortAudioSession::~PortAudioSession() {
  if (!owns_) return;
  std::lock_guard lock(session_mutex());
  if (--session_count == 0) Pa_Terminate();
}

PortAudioSession::PortAudioSession(PortAudioSession&& other) noexcept : owns_(other.owns_) {
  other.owns_ = false;
}

PortAudioSession& PortAudioSession::operator=(PortAudioSession&& other) noexcept {
  if (this != &other) {
    PortAudioSession old(std::move(*this));  // releases ours on scope exit
    owns_ = other.owns_;
    other.owns_ = false;
  }
  return *this;
}

int PortAudioSession::active_count() {
  std::lock_guard lock(session_mutex());
  return session_count;
}

std::vector<AudioDeviceEntry> list_audio_devices(const DeviceQuery& query) {
  const PortAudioSession session;
  const QuietStderr quiet;  // probing opens every device
  std::vector<AudioDeviceEntry> out;
  const int count = Pa_GetDeviceCount();
  for (int i = 0; i < count; ++i) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
    if (d == nullptr) continue;
    AudioDeviceEntry e;
    e.index = i;
    e.host_api = host_api_name(*d);
    e.name = d->name != nullptr ? d->name : "?";
    e.max_input_channels = d->maxInputChannels;
    e.max_output_channels = d->maxOutputChannels;
    e.default_sample_rate_hz = d->defaultSampleRate;
    e.default_high_input_latency_s = d->defaultHighInputLatency;
    e.default_high_output_latency_s = d->defaultHighOutputLatency;
    if (const PaHostApiInfo* h = Pa_GetHostApiInfo(d->hostApi)) {
      e.default_input = h->defaultInputDevice == i;
      e.default_output = h->defaultOutputDevice == i;
    }
    e.input_note = check_format(i, *d, StreamDirection::kInput, query.input_channels, query);
    e.output_note = check_format(i, *d, StreamDirection::kOutput, query.output_channels, query);
    e.input_rate_supported = e.input_note.empty();
    e.output_rate_supported = e.output_note.empty();
    out.push_back(std::move(e));
  }
  return out;
}

std::string format_device_list(const std::vector<AudioDeviceEntry>& devices,
                               const DeviceQuery& query) {
  std::ostringstream s;
  if (devices.empty()) {
    s << "No audio devices found (is the sound server running? For a loopback without "
         "hardware see tests/support/pulse_loopback.sh).\n";
    return s.str();
  }
  std::size_t api_width = 8, name_width = 6;
  for (const auto& d : devices) {
    api_width = std::max(api_width, d.host_api.size());
    name_width = std::max(name_width, d.name.size());
  }
  auto rate_cell = [](bool has, bool ok, const std::string& note) {
    if (!has) return std::string("-");
    return ok ? std::string("yes") : "no (" + note + ")";
  };
  std::ostringstream rate;
  rate << query.sample_rate_hz / 1000.0 << " kHz";
  s << std::left << std::setw(4) << "#" << std::setw(static_cast<int>(api_width) + 2)
    << "host API" << std::setw(static_cast<int>(name_width) + 2) << "device" << std::right
    << std::setw(4) << "in" << std::setw(5) << "out" << std::setw(10) << "default"
    << "  " << rate.str() << " in / out\n";
  for (const auto& d : devices) {
    std::ostringstream def;
    def << d.default_sample_rate_hz / 1000.0 << "k";
    std::string mark;
    if (d.default_input) mark += " (default in)";
    if (d.default_output) mark += " (default out)";
    s << std::left << std::setw(4) << d.index << std::setw(static_cast<int>(api_width) + 2)
      << d.host_api << std::setw(static_cast<int>(name_width) + 2) << d.name << std::right
      << std::setw(4) << d.max_input_channels << std::setw(5) << d.max_output_channels
      << std::setw(10) << def.str() << "  "
      << rate_cell(d.max_input_channels > 0, d.input_rate_supported, d.input_note) << " / "
      << rate_cell(d.max_output_channels > 0, d.output_rate_supported, d.output_note) << mark
      << "\n";
  }
  s << "Checked: float32 at " << query.sample_rate_hz << " Hz with ";
  auto channels = [](int n) { return n > 0 ? std::to_string(n) : std::string("all"); };
  s << channels(query.input_channels) << " input and " << channels(query.output_channels)
    << " output channels.\n";
  return s.str();
}

std::string describe_available_devices() {
  std::ostringstream s;
  const int count = Pa_GetDeviceCount();
  int listed = 0;
  for (int i = 0; i < count; ++i) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
    if (d == nullptr) continue;
    s << (listed++ ? ", " : "") << host_api_name(*d) << ": " << d->name << " ("
      << d->maxInputChannels << " in, " << d->maxOutputChannels << " out)";
  }
  if (listed == 0) return "none (no sound server or interface found)";
  return s.str();
}

int find_audio_device(const std::string& host_api, const std::string& name,
                      StreamDirection direction) {
  const int count = Pa_GetDeviceCount();
  if (count < 0)
    throw Error(std::string("portaudio: cannot list devices: ") + Pa_GetErrorText(count));
  const char* dir = direction_word(direction);

  if (name.empty()) {
    // The default device of the named host API, else PortAudio's default.
    PaDeviceIndex def = paNoDevice;
    if (!host_api.empty()) {
      bool api_found = false;
      for (int a = 0; a < Pa_GetHostApiCount(); ++a) {
        const PaHostApiInfo* h = Pa_GetHostApiInfo(a);
        if (h == nullptr || !contains_ci(h->name, host_api)) continue;
        api_found = true;
        def = direction == StreamDirection::kInput ? h->defaultInputDevice
                                                   : h->defaultOutputDevice;
        break;
      }
      if (!api_found)
        throw Error("portaudio: no host API matching \"" + host_api +
                    "\"; available devices: " + describe_available_devices());
    } else {
      def = direction == StreamDirection::kInput ? Pa_GetDefaultInputDevice()
                                                 : Pa_GetDefaultOutputDevice();
    }
    if (def == paNoDevice)
      throw Error(std::string("portaudio: no default ") + dir + " device" +
                  (host_api.empty() ? "" : " for host API \"" + host_api + "\"") +
                  "; available: " + describe_available_devices());
    return def;
  }

  std::vector<int> exact, partial;
  for (int i = 0; i < count; ++i) {
    const PaDeviceInfo* d = Pa_GetDeviceInfo(i);
    if (d == nullptr || d->name == nullptr) continue;
    if (!host_api.empty() && !contains_ci(host_api_name(*d), host_api)) continue;
    if (lower(d->name) == lower(name))
      exact.push_back(i);
    else if (contains_ci(d->name, name))
      partial.push_back(i);
  }
  // Prefer devices that can serve the direction: "pulse" may name both an
  // input-only and a full device on some host APIs.
  auto pick = [&](const std::vector<int>& v) {
    std::vector<int> capable;
    for (int i : v)
      if (channels_of(*Pa_GetDeviceInfo(i), direction) > 0) capable.push_back(i);
    return capable.empty() ? v : capable;
  };
  const std::vector<int> exact_ok = pick(exact);
  if (!exact_ok.empty()) return exact_ok.front();
  const std::vector<int> partial_ok = pick(partial);
  if (partial_ok.size() == 1) return partial_ok.front();
  const std::string where = host_api.empty() ? "" : " on host API \"" + host_api + "\"";
  if (partial_ok.size() > 1) {
    std::ostringstream s;
    s << "portaudio: " << dir << " device name \"" << name << "\"" << where
      << " is ambiguous, it matches ";
    for (std::size_t k = 0; k < partial_ok.size(); ++k) {
      const PaDeviceInfo* d = Pa_GetDeviceInfo(partial_ok[k]);
      s << (k ? ", " : "") << "\"" << d->name << "\" (" << host_api_name(*d) << ")";
    }
    s << ": give more of the name";
    throw Error(s.str());
  }
  throw Error("portaudio: no " + std::string(dir) + " device matching \"" + name + "\"" + where +
              "; available: " + describe_available_devices());
}

}  // namespace metrack::io
