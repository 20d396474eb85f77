#include "io/audio_file.h"

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <sstream>
#include <vector>

#include <sndfile.h>

#include "core/error.h"
#include "io/input_file.h"

namespace metrack::io {

struct AudioReader::Handle {
  SNDFILE* file = nullptr;
  ~Handle() {
    if (file) sf_close(file);
  }
};

struct AudioWriter::Handle {
  SNDFILE* file = nullptr;
  ~Handle() {
    if (file) sf_close(file);
  }
};

namespace {

std::string describe_format(int format) {
  SF_FORMAT_INFO major{}, sub{};
  major.format = format & SF_FORMAT_TYPEMASK;
  sub.format = format & SF_FORMAT_SUBMASK;
  sf_command(nullptr, SFC_GET_FORMAT_INFO, &major, sizeof(major));
  sf_command(nullptr, SFC_GET_FORMAT_INFO, &sub, sizeof(sub));
  std::string s = major.name ? major.name : "?";
  if (sub.name) s += std::string(" (") + sub.name + ")";
  return s;
}

// libsndfile opens a file whose data chunk is shorter than its header says and
// silently shortens it; its log then reads "data : N (should be M)".
bool header_promises_more(SNDFILE* f) {
  char log[8192] = {};
  sf_command(f, SFC_GET_LOG_INFO, log, sizeof(log));
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line))
    if (line.rfind("data", 0) == 0 && line.find("should be") != std::string::npos) return true;
  return false;
}

// The header fields libsndfile's log lists ("  Channels      : 18"), by name;
// a value keeps its first word ("0 (should not be 0)" -> "0").
std::map<std::string, std::string> header_fields(SNDFILE* f) {
  char log[8192] = {};
  sf_command(f, SFC_GET_LOG_INFO, log, sizeof(log));
  std::map<std::string, std::string> out;
  std::istringstream lines(log);
  std::string line;
  while (std::getline(lines, line)) {
    const auto colon = line.find(" : ");
    if (colon == std::string::npos) continue;
    const auto b = line.find_first_not_of(' ');
    auto e = line.find_last_not_of(' ', colon);
    if (b == std::string::npos || e == std::string::npos || e < b) continue;
    std::string value = line.substr(colon + 3);
    value = value.substr(0, value.find(' '));
    out.emplace(line.substr(b, e - b + 1), value);
  }
  return out;
}

std::string field(const std::map<std::string, std::string>& h, const char* key) {
  const auto it = h.find(key);
  return it == h.end() ? std::string() : it->second;
}

// "18 channels of 32-bit samples, block align 72" from what the header says.
std::string header_summary(const std::map<std::string, std::string>& h) {
  const std::string ch = field(h, "Channels"), bits = field(h, "Bit Width"),
                    block = field(h, "Block Align");
  if (ch.empty() || bits.empty()) return {};
  std::string s = ch + " channels of " + bits + "-bit samples";
  if (!block.empty()) s += ", block align " + block;
  return s;
}

// WAV, WAVEX, RF64 and W64 headers give the bytes of one frame (block align)
// besides the channels and the sample width. For uncompressed samples they
// must agree: a header edited in one field (36 channels, or 64-bit samples,
// over 18-channel float32 data) is otherwise read as a valid file of other
// channels, and every estimate comes out n/a.
void check_header_consistent(SNDFILE* f, const SF_INFO& info, const std::string& path) {
  const int major = info.format & SF_FORMAT_TYPEMASK, sub = info.format & SF_FORMAT_SUBMASK;
  if (major != SF_FORMAT_WAV && major != SF_FORMAT_WAVEX && major != SF_FORMAT_RF64 &&
      major != SF_FORMAT_W64)
    return;
  const bool uncompressed = sub == SF_FORMAT_PCM_S8 || sub == SF_FORMAT_PCM_U8 ||
                            sub == SF_FORMAT_PCM_16 || sub == SF_FORMAT_PCM_24 ||
                            sub == SF_FORMAT_PCM_32 || sub == SF_FORMAT_FLOAT ||
                            sub == SF_FORMAT_DOUBLE;
  if (!uncompressed) return;
  const auto h = header_fields(f);
  const std::string block = field(h, "Block Align"), bits = field(h, "Bit Width");
  if (block.empty() || bits.empty()) return;
  const long block_bytes = std::strtol(block.c_str(), nullptr, 10);
  const long bit_width = std::strtol(bits.c_str(), nullptr, 10);
  const long needed = static_cast<long>(info.channels) * ((bit_width + 7) / 8);
  if (block_bytes != needed)
    throw Error(path + ": damaged header: " + std::to_string(info.channels) + " channels of " +
                std::to_string(bit_width) + "-bit samples need " + std::to_string(needed) +
                " bytes a frame, but its block align says " + std::to_string(block_bytes) +
                " (a header edited, or written by a broken tool): its samples cannot be told "
                "apart");
}

}  // namespace

AudioReader::AudioReader(const std::string& path) : h_(std::make_unique<Handle>()), path_(path) {
  check_input_file(path, "audio file");
  SF_INFO sfinfo{};
  h_->file = sf_open(path.c_str(), SFM_READ, &sfinfo);
  if (!h_->file) {
    // libsndfile's own words, except its "Unspecified internal error.", which
    // it gives for a header it cannot make sense of (a sample width of 0 or 12
    // bits): say that, and what the header claims.
    std::string why = sf_strerror(nullptr);
    const std::string claims = header_summary(header_fields(nullptr));
    if (why.find("nspecified internal error") != std::string::npos)
      why = "damaged header: libsndfile cannot decode its sample format";
    if (!claims.empty()) why += "; the header says " + claims;
    throw Error(path + ": cannot read audio (" + why + ")");
  }
  info_.sample_rate_hz = sfinfo.samplerate;
  info_.channels = sfinfo.channels;
  info_.frames = sfinfo.frames;
  info_.format = describe_format(sfinfo.format);
  check_header_consistent(h_->file, sfinfo, path);
  if (header_promises_more(h_->file))
    throw Error(path +
                ": truncated: the file ends before the length its header gives "
                "(an interrupted copy or recording?)");
}

AudioReader::~AudioReader() = default;

SampleIndex AudioReader::read(float* interleaved, SampleIndex frames) {
  const sf_count_t got = sf_readf_float(h_->file, interleaved, frames);
  position_ += got;
  if (got < frames && position_ < info_.frames)
    throw Error(path_ + ": truncated or unreadable after frame " + std::to_string(position_) +
                " of " + std::to_string(info_.frames) + " (" + sf_strerror(h_->file) + ")");
  return got;
}

void AudioReader::seek(SampleIndex frame) {
  if (frame < 0 || frame > info_.frames)
    throw Error(path_ + ": cannot seek to frame " + std::to_string(frame) + " of " +
                std::to_string(info_.frames));
  if (sf_seek(h_->file, static_cast<sf_count_t>(frame), SEEK_SET) < 0)
    throw Error(path_ + ": cannot seek to frame " + std::to_string(frame));
  position_ = frame;
}

void AudioReader::rewind() {
  if (sf_seek(h_->file, 0, SEEK_SET) < 0) throw Error(path_ + ": cannot seek to the start");
  position_ = 0;
}

AudioContainer audio_container_for(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  for (auto& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == ".wav" || ext == ".wave") return AudioContainer::kWav;
  if (ext == ".w64") return AudioContainer::kW64;
  if (ext == ".rf64") return AudioContainer::kRf64;
  if (ext == ".caf") return AudioContainer::kCaf;
  if (ext == ".flac") return AudioContainer::kFlac;
  throw Error(path + ": an audio file is named .wav, .w64, .rf64, .caf or .flac");
}

AudioWriter::AudioWriter(const std::string& path, int channels, double sample_rate_hz,
                         AudioContainer container)
    : h_(std::make_unique<Handle>()), path_(path), channels_(channels) {
  SF_INFO sfinfo{};
  sfinfo.samplerate = static_cast<int>(std::lround(sample_rate_hz));
  sfinfo.channels = channels;
  switch (container) {
    case AudioContainer::kWav:
    case AudioContainer::kRf64:
      sfinfo.format = SF_FORMAT_RF64 | SF_FORMAT_FLOAT;
      break;
    case AudioContainer::kW64:
      sfinfo.format = SF_FORMAT_W64 | SF_FORMAT_FLOAT;
      break;
    case AudioContainer::kCaf:
      sfinfo.format = SF_FORMAT_CAF | SF_FORMAT_FLOAT;
      break;
    case AudioContainer::kFlac:
      if (channels > 8)
        throw Error(path + ": FLAC holds at most 8 channels, not " + std::to_string(channels));
      sfinfo.format = SF_FORMAT_FLAC | SF_FORMAT_PCM_24;
      break;
  }
  h_->file = sf_open(path.c_str(), SFM_WRITE, &sfinfo);
  if (!h_->file) throw Error(path + ": cannot write audio (" + sf_strerror(nullptr) + ")");
  if (container == AudioContainer::kWav)
    sf_command(h_->file, SFC_RF64_AUTO_DOWNGRADE, nullptr, SF_TRUE);
}

AudioWriter::~AudioWriter() = default;

void AudioWriter::write(const float* interleaved, SampleIndex frames) {
  if (!h_->file) throw Error(path_ + ": already closed");
  if (sf_writef_float(h_->file, interleaved, frames) != frames)
    throw Error(path_ + ": write failed (" + sf_strerror(h_->file) + ")");
}

void AudioWriter::close() {
  if (!h_->file) return;
  const int rc = sf_close(h_->file);
  h_->file = nullptr;
  if (rc != 0) throw Error(path_ + ": closing failed (" + sf_error_number(rc) + ")");
}

void check_long_enough(const AudioInfo& info, const std::string& audio_path, const Rig& rig) {
  const SampleIndex F = rig.frame_size, L = rig.matched_filter_length;
  const SampleIndex needed = (L + F - 1) / F * F;
  if (info.frames <= 0) throw Error(audio_path + ": holds no samples");
  if (info.frames < needed) {
    std::ostringstream s;
    s << audio_path << ": " << info.frames << " samples ("
      << 1e3 * info.frames / info.sample_rate_hz
      << " ms), fewer than one estimate needs: " << needed << " samples ("
      << 1e3 * needed / rig.sample_rate_hz << " ms, the " << 1e3 * L / rig.sample_rate_hz
      << " ms matched-filter window in whole frames)";
    throw Error(s.str());
  }
}

void check_audio_matches_rig(const AudioInfo& info, const std::string& audio_path, const Rig& rig,
                             const std::string& rig_path) {
  if (std::abs(info.sample_rate_hz - rig.sample_rate_hz) > 1e-9) {
    std::ostringstream s;
    s << audio_path << ": sample rate " << info.sample_rate_hz << " Hz, the rig expects "
      << rig.sample_rate_hz << " Hz (" << rig_path << ")";
    throw Error(s.str());
  }
  // Name the first rig channel the file does not have.
  for (std::size_t a = 0; a < rig.actuators.size(); ++a)
    for (std::size_t j = 0; j < rig.actuators[a].coils.size(); ++j) {
      const int ch = rig.actuators[a].coils[j].current_channel;
      if (ch >= info.channels)
        throw Error(rig_path + ": actuators[" + std::to_string(a) + "].coils[" + std::to_string(j) +
                    "].current_channel: " + std::to_string(ch) + ", but " + audio_path + " has " +
                    std::to_string(info.channels) + " channels");
    }
  for (std::size_t s = 0; s < rig.sensors.size(); ++s)
    for (std::size_t i = 0; i < rig.sensors[s].elements.size(); ++i) {
      const int ch = rig.sensors[s].elements[i].input_channel;
      if (ch >= info.channels)
        throw Error(rig_path + ": sensors[" + std::to_string(s) + "].elements[" +
                    std::to_string(i) + "].input_channel: " + std::to_string(ch) + ", but " +
                    audio_path + " has " + std::to_string(info.channels) + " channels");
    }
}

}  // namespace metrack::io
