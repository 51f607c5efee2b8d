// Corpus replay without libFuzzer: runs a fuzz target's LLVMFuzzerTestOneInput
// once on every file of the given directories (or on the given files), in
// name order, so that the normal (gcc) build replays each seed corpus and
// every regression input under ctest (tests/fuzz/README.md).
//
//   <target>_fuzz_replay DIR_OR_FILE...
//
// Files whose name starts with '.' (.gitkeep) are skipped. Exits 0 when every
// input ran and at least one did; 1 on a missing argument path, an empty
// replay, or an exception that left the target (the file is named; anything
// but gads::InputError leaving it is a finding, and InputError must not
// leave it either: the targets catch it). A crash or a failed FUZZ_EXPECT
// aborts the process, after the file name is printed.
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "fuzz_util.h"

namespace fs = std::filesystem;

namespace {

std::vector<fs::path> Inputs(const fs::path& arg) {
  std::vector<fs::path> out;
  if (fs::is_directory(arg)) {
    for (const auto& entry : fs::directory_iterator(arg)) {
      if (entry.is_regular_file() && entry.path().filename().string().rfind('.', 0) != 0) {
        out.push_back(entry.path());
      }
    }
    std::sort(out.begin(), out.end());
  } else if (fs::is_regular_file(arg)) {
    out.push_back(arg);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s DIR_OR_FILE...\n", argv[0]);
    return 1;
  }
  int replayed = 0;
  for (int i = 1; i < argc; ++i) {
    const fs::path arg(argv[i]);
    if (!fs::exists(arg)) {
      std::fprintf(stderr, "replay: %s does not exist\n", argv[i]);
      return 1;
    }
    for (const fs::path& file : Inputs(arg)) {
      std::ifstream in(file, std::ios::binary);
      const std::vector<char> bytes((std::istreambuf_iterator<char>(in)),
                                    std::istreambuf_iterator<char>());
      if (in.bad()) {
        std::fprintf(stderr, "replay: cannot read %s\n", file.c_str());
        return 1;
      }
      // Printed first, so that a crash below names its input.
      std::fprintf(stderr, "replay: %s (%zu bytes)\n", file.c_str(), bytes.size());
      try {
        LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(bytes.data()),
                               bytes.size());
      } catch (const std::exception& e) {
        std::fprintf(stderr, "replay: FINDING: %s: exception left the target: %s\n",
                     file.c_str(), e.what());
        return 1;
      } catch (...) {
        std::fprintf(stderr, "replay: FINDING: %s: unknown exception left the target\n",
                     file.c_str());
        return 1;
      }
      ++replayed;
    }
  }
  if (replayed == 0) {
    std::fprintf(stderr, "replay: no inputs found (a corpus must not be empty)\n");
    return 1;
  }
  std::fprintf(stderr, "replay: %d inputs, no finding\n", replayed);
  return 0;
}
