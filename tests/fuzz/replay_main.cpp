// Corpus replay without libFuzzer (GCC builds, ctest): feeds every regular
// file of each argument (a file, or a directory walked recursively) to
// LLVMFuzzerTestOneInput, once, in sorted order. README.md files and dot files
// are skipped (they document the folders). A finding crashes the process
// (abort, trap or sanitizer report), which is what ctest sees; a target that
// returns non-zero is counted and fails the run too.
//
//   fuzz_replay_<name> DIR_OR_FILE...
#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <system_error>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

namespace fs = std::filesystem;

namespace {

bool replayable(const fs::path& p) {
  const std::string name = p.filename().string();
  return !name.empty() && name[0] != '.' && name != "README.md";
}

void collect(const fs::path& arg, std::vector<fs::path>& out, int& errors) {
  std::error_code ec;
  if (fs::is_regular_file(arg, ec)) {
    out.push_back(arg);
    return;
  }
  if (!fs::is_directory(arg, ec)) {
    std::fprintf(stderr, "replay: %s: no such file or directory\n", arg.c_str());
    ++errors;
    return;
  }
  for (fs::recursive_directory_iterator it(arg, ec), end; it != end; it.increment(ec)) {
    if (ec) break;
    if (it->is_regular_file(ec) && replayable(it->path())) out.push_back(it->path());
  }
  if (ec) {
    std::fprintf(stderr, "replay: %s: %s\n", arg.c_str(), ec.message().c_str());
    ++errors;
  }
}

}  // namespace

int main(int argc, char** argv) {
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR_OR_FILE...\n", argv[0]);
    return 2;
  }
  int errors = 0;
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) collect(argv[i], inputs, errors);
  std::sort(inputs.begin(), inputs.end());
  std::size_t bytes = 0;
  int rejected = 0;
  for (const auto& p : inputs) {
    std::ifstream in(p, std::ios::binary);
    if (!in) {
      std::fprintf(stderr, "replay: %s: cannot read\n", p.c_str());
      ++errors;
      continue;
    }
    const std::vector<char> data{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
    bytes += data.size();
    // Named before the call: if it crashes, the last line says which input.
    std::fprintf(stderr, "replay: %s\n", p.c_str());
    if (LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(data.data()), data.size()) != 0)
      ++rejected;
  }
  std::printf("replay: %zu inputs (%zu bytes), %d rejected, %d errors\n", inputs.size(), bytes,
              rejected, errors);
  return errors == 0 && rejected == 0 ? 0 : 1;
}
