#pragma once
// The audio interfaces PortAudio sees (for `metrack devices` and the studio's
// device picker), the lookup of one by host API and name, and the RAII guard
// around Pa_Initialize / Pa_Terminate that every PortAudio user holds.
//
// PortAudio's device list is a snapshot taken by Pa_Initialize: a server
// (PulseAudio, JACK) started later is seen only once the last session has
// ended and a new one begins.
#include <string>
#include <vector>

namespace metrack::io {

// Holds PortAudio initialized. Reference counted and safe to nest or to hold
// from several threads: the first session calls Pa_Initialize, the last one
// Pa_Terminate. The first one also silences ALSA's and JACK's console chatter
// during device probing (set METRACK_AUDIO_DEBUG=1 to keep it) and keeps
// JACK from launching a server of its own (JACK_NO_START_SERVER, unless set).
//
// Lifecycle: construct (throws metrack::Error if PortAudio cannot start) ->
// use any Pa_* function -> destroy. Not copyable; movable.
class PortAudioSession {
 public:
  PortAudioSession();
  ~PortAudioSession();
  PortAudioSession(PortAudioSession&& other) noexcept;
  PortAudioSession& operator=(PortAudioSession&& other) noexcept;
  PortAudioSession(const PortAudioSession&) = delete;
  PortAudioSession& operator=(const PortAudioSession&) = delete;

  // Number of live sessions (for tests).
  static int active_count();

 private:
  bool owns_ = false;
};

// While one exists, the process's stderr (fd 2) goes to /dev/null, unless
// METRACK_AUDIO_DEBUG is set (and not 0). For the Pa_* calls that open ALSA
// devices (probing, Pa_IsFormatSupported, Pa_OpenStream): PortAudio's ALSA
// host API reports a failed snd_pcm_open itself ("Expression 'ret' failed in
// 'src/hostapi/alsa/pa_linux_alsa.c', line: 1736") through PaUtil_DebugPrint,
// which writes to stderr; ALSA's error handler never sees it, and the setter
// of PortAudio's print function (PaUtil_SetDebugPrintFunction) is not exported
// by libportaudio2 19.6. What matters comes back as a PortAudio error code.
// Another thread's stderr output in that window (a few ms) is lost too.
//
// Lifecycle: construct (flushes stderr, redirects) -> the Pa_* calls ->
// destroy (flushes, restores). Nests and may be held from several threads.
class QuietStderr {
 public:
  QuietStderr();
  ~QuietStderr();
  QuietStderr(const QuietStderr&) = delete;
  QuietStderr& operator=(const QuietStderr&) = delete;
};

struct AudioDeviceEntry {
  int index = -1;            // PortAudio device index (valid for this session only)
  std::string host_api;      // "ALSA", "JACK Audio Connection Kit", ...
  std::string name;          // "pulse", "UMC1820: USB Audio (hw:1,0)", ...
  int max_input_channels = 0;
  int max_output_channels = 0;
  double default_sample_rate_hz = 0.0;
  double default_high_input_latency_s = 0.0;
  double default_high_output_latency_s = 0.0;
  bool default_input = false;   // the default input device of its host API
  bool default_output = false;
  // Pa_IsFormatSupported at the query's rate, float32, with the query's
  // channel counts (or, where the query gives none, every channel the device
  // has: what PortAudioDevice opens). False where the device has too few.
  bool input_rate_supported = false;
  bool output_rate_supported = false;
  std::string input_note, output_note;  // why not, empty where supported
};

struct DeviceQuery {
  double sample_rate_hz = 48000.0;
  int input_channels = 0;   // 0: all the device has
  int output_channels = 0;  // 0: all the device has
  double suggested_latency_s = 0.1;
};

// Every device of every host API, in PortAudio's order. Probing opens each
// device briefly (a fraction of a second in all). Throws metrack::Error only
// if PortAudio cannot start.
std::vector<AudioDeviceEntry> list_audio_devices(const DeviceQuery& query = {});

// The table `metrack devices` prints: one line per device with its channels
// and whether the query's rate works, then the query it was checked against.
std::string format_device_list(const std::vector<AudioDeviceEntry>& devices,
                               const DeviceQuery& query = {});

enum class StreamDirection { kInput, kOutput };

// Finds the device for one direction (needs a live PortAudioSession).
// host_api: case-insensitive substring of the host API's name, empty = any.
// name: case-insensitive; an exact match wins, else a unique substring match;
// empty = the default device of the host API (or of PortAudio). Among several
// matches, devices that have channels in `direction` are preferred. Throws
// metrack::Error naming what was asked for and listing the available devices.
int find_audio_device(const std::string& host_api, const std::string& name,
                      StreamDirection direction);

// "ALSA: pulse (32 in, 32 out)" lines of every device, for error messages.
std::string describe_available_devices();

}  // namespace metrack::io
