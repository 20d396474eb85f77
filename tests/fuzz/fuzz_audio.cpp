// libFuzzer target: audio file -> metrack::io::AudioReader (io/audio_file.h,
// libsndfile): open, read every frame in blocks of 512, rewind, read again.
// The input is written to a per-process temporary file.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/error.h"
#include "io/audio_file.h"
#include "tests/fuzz/fuzz_common.h"

namespace {

constexpr metrack::SampleIndex kBlockFrames = 512;

void read_to_end(metrack::io::AudioReader& reader, std::vector<float>& buf) {
  while (reader.read(buf.data(), kBlockFrames) > 0) {
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string& path = metrack::fuzz::temp_input("audio.wav").write(data, size);
  try {
    metrack::io::AudioReader reader(path);
    const int channels = reader.info().channels;
    // libsndfile refuses files without channels; the guard keeps the buffer
    // size meaningful should it ever report 0.
    if (channels <= 0) return 0;
    std::vector<float> buf(static_cast<std::size_t>(channels) * kBlockFrames);
    read_to_end(reader, buf);
    reader.rewind();
    read_to_end(reader, buf);
  } catch (const metrack::Error& e) {
    metrack::fuzz::check_names_origin(e, path);
  }
  return 0;
}
