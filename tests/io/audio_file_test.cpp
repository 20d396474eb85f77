#include "io/audio_file.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <vector>

#include <gtest/gtest.h>
#include <sndfile.h>

#include "core/sim/hardware.h"
#include "tests/support/temp_dir.h"

namespace metrack::io {
namespace {

std::vector<float> ramp(int frames, int channels) {
  std::vector<float> v(static_cast<std::size_t>(frames) * channels);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = static_cast<float>((i % 977) / 1000.0 - 0.4);
  return v;
}

void write_pcm16(const std::string& path, int channels, int rate, int frames) {
  SF_INFO info{};
  info.samplerate = rate;
  info.channels = channels;
  info.format = SF_FORMAT_WAV | SF_FORMAT_PCM_16;
  SNDFILE* f = sf_open(path.c_str(), SFM_WRITE, &info);
  std::vector<short> zeros(static_cast<std::size_t>(frames) * channels, 0);
  sf_writef_short(f, zeros.data(), frames);
  sf_close(f);
}

TEST(AudioFile, FloatRoundTripIsExact) {
  test::TempDir dir;
  const auto samples = ramp(10000, 18);
  {
    AudioWriter w(dir.file("a.wav"), 18, 48000);
    w.write(samples.data(), 4000);
    w.write(samples.data() + 4000 * 18, 6000);
    w.close();
  }
  AudioReader r(dir.file("a.wav"));
  EXPECT_EQ(r.info().channels, 18);
  EXPECT_EQ(r.info().frames, 10000);
  EXPECT_EQ(r.info().sample_rate_hz, 48000);
  std::vector<float> back(samples.size());
  EXPECT_EQ(r.read(back.data(), 10000), 10000);
  EXPECT_EQ(back, samples);
  EXPECT_EQ(r.read(back.data(), 10), 0);
  r.rewind();
  EXPECT_EQ(r.read(back.data(), 5), 5);
}

TEST(AudioFile, SampleRateMismatchNamesBothRates) {
  test::TempDir dir;
  write_pcm16(dir.file("w.wav"), 18, 44100, 100);
  AudioReader r(dir.file("w.wav"));
  const std::string msg = test::error_message(
      [&] { check_audio_matches_rig(r.info(), "w.wav", sim::default_rig(), "rig.json"); });
  EXPECT_EQ(msg, "w.wav: sample rate 44100 Hz, the rig expects 48000 Hz (rig.json)");
}

TEST(AudioFile, TooFewChannelsNamesTheRigChannel) {
  test::TempDir dir;
  write_pcm16(dir.file("w.wav"), 16, 48000, 100);
  AudioReader r(dir.file("w.wav"));
  const std::string msg = test::error_message(
      [&] { check_audio_matches_rig(r.info(), "w.wav", sim::default_rig(), "rig.json"); });
  EXPECT_EQ(msg, "rig.json: actuators[1].coils[1].current_channel: 16, but w.wav has 16 channels");
}

TEST(AudioFile, TruncatedWavIsAnError) {
  test::TempDir dir;
  const auto samples = ramp(20000, 18);
  {
    AudioWriter w(dir.file("a.wav"), 18, 48000);
    w.write(samples.data(), 20000);
    w.close();
  }
  std::filesystem::resize_file(dir.file("a.wav"), 700000);
  const std::string msg = test::error_message([&] { AudioReader r(dir.file("a.wav")); });
  EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
  EXPECT_NE(msg.find("a.wav"), std::string::npos) << msg;
}

TEST(AudioFile, NotAnAudioFileIsAnError) {
  test::TempDir dir;
  std::ofstream(dir.file("x.wav")) << "this is text";
  const std::string msg = test::error_message([&] { AudioReader r(dir.file("x.wav")); });
  EXPECT_NE(msg.find("cannot read audio"), std::string::npos) << msg;
}

// A float WAV written byte by byte, so that single header fields can lie:
// `channels` and `bits` are what the header says, the data is always 18
// channels of float32.
void write_edited_wav(const std::string& path, int channels, int bits, int block_align = 18 * 4) {
  const int frames = 4800;
  std::string data;
  for (int n = 0; n < frames; ++n)
    for (int c = 0; c < 18; ++c) {
      const float v = static_cast<float>(0.1 * std::sin(0.01 * n * (c + 1)));
      data.append(reinterpret_cast<const char*>(&v), 4);
    }
  auto u16 = [](std::string& s, std::uint16_t v) { s.append(reinterpret_cast<char*>(&v), 2); };
  auto u32 = [](std::string& s, std::uint32_t v) { s.append(reinterpret_cast<char*>(&v), 4); };
  std::string fmt;
  u16(fmt, 3);  // WAVE_FORMAT_IEEE_FLOAT
  u16(fmt, static_cast<std::uint16_t>(channels));
  u32(fmt, 48000);
  u32(fmt, static_cast<std::uint32_t>(48000 * block_align));
  u16(fmt, static_cast<std::uint16_t>(block_align));
  u16(fmt, static_cast<std::uint16_t>(bits));
  std::string body = "WAVEfmt ";
  u32(body, static_cast<std::uint32_t>(fmt.size()));
  body += fmt + "data";
  u32(body, static_cast<std::uint32_t>(data.size()));
  body += data;
  std::string file = "RIFF";
  u32(file, static_cast<std::uint32_t>(body.size()));
  std::ofstream(path, std::ios::binary) << file << body;
}

TEST(AudioFile, TheHandWrittenWavIsReadAsWritten) {
  test::TempDir dir;
  write_edited_wav(dir.file("ok.wav"), 18, 32);
  AudioReader r(dir.file("ok.wav"));
  EXPECT_EQ(r.info().channels, 18);
  EXPECT_EQ(r.info().frames, 4800);
}

// A header claiming 36 channels (or 64-bit samples) over 18-channel float32
// data was processed to all n/a with exit 0: the frame size the header gives
// (its block align) contradicts its channels and sample width.
TEST(AudioFile, AHeaderWhoseFieldsContradictEachOtherIsRefused) {
  test::TempDir dir;
  write_edited_wav(dir.file("ch36.wav"), 36, 32);
  std::string msg = test::error_message([&] { AudioReader r(dir.file("ch36.wav")); });
  EXPECT_EQ(msg.rfind(dir.file("ch36.wav") + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("36 channels"), std::string::npos) << msg;
  EXPECT_NE(msg.find("block align says 72"), std::string::npos) << msg;

  write_edited_wav(dir.file("b64.wav"), 18, 64);
  msg = test::error_message([&] { AudioReader r(dir.file("b64.wav")); });
  EXPECT_EQ(msg.rfind(dir.file("b64.wav") + ": ", 0), 0u) << msg;
  EXPECT_NE(msg.find("64-bit"), std::string::npos) << msg;
}

// libsndfile's "Unspecified internal error." said neither which file nor
// what is wrong.
TEST(AudioFile, LibsndfilesInternalErrorIsToldAsADamagedHeader) {
  test::TempDir dir;
  for (int bits : {0, 12}) {
    const std::string path = dir.file("bits" + std::to_string(bits) + ".wav");
    write_edited_wav(path, 18, bits);
    const std::string msg = test::error_message([&] { AudioReader r(path); });
    EXPECT_EQ(msg.rfind(path + ": ", 0), 0u) << msg;
    EXPECT_EQ(msg.find("Unspecified internal error"), std::string::npos) << msg;
    EXPECT_NE(msg.find("header"), std::string::npos) << msg;
    EXPECT_NE(msg.find(std::to_string(bits) + "-bit"), std::string::npos) << msg;
  }
}

}  // namespace
}  // namespace metrack::io
