#pragma once
/// @file
/// What the fuzz targets of tests/fuzz share: the libFuzzer entry point's
/// declaration, FUZZ_EXPECT for the properties a target checks on what a
/// reader returns, and a temporary file for the readers that take a path.
///
/// The contract every target follows: the production entry point runs on
/// the input; gads::InputError (the project's "bad input" error) is the
/// expected outcome for garbage and is ignored. Anything else is a finding:
/// another exception (it leaves LLVMFuzzerTestOneInput, std::terminate
/// aborts), a crash, a sanitizer report, or a failed FUZZ_EXPECT.

#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <string>

#include <opencv2/core.hpp>

#include "gads/core/depth_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

/// Aborts with a message naming the failed property (a finding).
#define FUZZ_EXPECT(cond, what)                                                  \
  do {                                                                           \
    if (!(cond)) {                                                               \
      std::fprintf(stderr, "fuzz: property failed: %s (%s) at %s:%d\n", (what), \
                   #cond, __FILE__, __LINE__);                                   \
      std::abort();                                                              \
    }                                                                            \
  } while (0)

namespace gads::fuzz {

/// The input as a string (the readers take std::string bytes).
inline std::string Bytes(const std::uint8_t* data, std::size_t size) {
  return std::string(reinterpret_cast<const char*>(data), size);
}

/// One file per process, rewritten with each input, removed at exit: for
/// the readers that only take a path. In /dev/shm when it is writable (no
/// disk traffic at fuzzing rates), else $TMPDIR or /tmp.
class TempFile {
 public:
  /// `extension` (".png") selects the reader's format.
  explicit TempFile(const std::string& extension) {
    std::string dir = "/dev/shm";
    if (access(dir.c_str(), W_OK) != 0) {
      const char* tmp = std::getenv("TMPDIR");
      dir = tmp != nullptr && *tmp != '\0' ? tmp : "/tmp";
    }
    path_ = dir + "/gads-fuzz-" + std::to_string(getpid()) + extension;
  }
  ~TempFile() { std::remove(path_.c_str()); }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  /// Replaces the file's contents with `size` bytes; returns its path.
  const std::string& Write(const std::uint8_t* data, std::size_t size) {
    std::ofstream out(path_, std::ios::binary | std::ios::trunc);
    out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    out.close();
    FUZZ_EXPECT(!out.fail(), "writing the temporary input file");
    return path_;
  }

 private:
  std::string path_;
};

/// What every depth reader promises about a map it returns: CV_32FC1 and
/// each pixel either 0 (missing) or a finite depth inside `range`.
inline void ExpectSanitizedDepth(const cv::Mat& depth, const DepthRange& range) {
  FUZZ_EXPECT(!depth.empty() && depth.type() == CV_32FC1, "depth map is a non-empty CV_32FC1");
  // SanitizeDepth compares in float.
  const float lo = static_cast<float>(range.z_min), hi = static_cast<float>(range.z_max);
  for (int r = 0; r < depth.rows; ++r) {
    const float* row = depth.ptr<float>(r);
    for (int c = 0; c < depth.cols; ++c) {
      const float z = row[c];
      FUZZ_EXPECT(z == 0.0f || (z >= lo && z <= hi),
                  "every depth is 0 (missing) or inside the depth range");
    }
  }
}

}  // namespace gads::fuzz
