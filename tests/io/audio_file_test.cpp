#include "io/audio_file.h"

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

}  // namespace
}  // namespace metrack::io
