#include "gads/core/image_codecs.h"

#include <dlfcn.h>

#include <mutex>
#include <vector>

#include "gads/core/check.h"

namespace gads {
namespace {

// The two entry points, as OpenCV 4 declares them (cv::String is std::string).
using ImreadFn = cv::Mat (*)(const std::string&, int);
using ImwriteFn = bool (*)(const std::string&, const cv::_InputArray&, const std::vector<int>&);

// Their symbols in libopencv_imgcodecs (Itanium C++ ABI, as GCC and Clang mangle them).
constexpr char kImreadSymbol[] = "_ZN2cv6imreadERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEEi";
constexpr char kImwriteSymbol[] =
    "_ZN2cv7imwriteERKNSt7__cxx1112basic_stringIcSt11char_traitsIcESaIcEEERKNS_11_InputArrayERKSt6"
    "vectorIiSaIiEE";

struct Codecs {
  ImreadFn imread = nullptr;
  ImwriteFn imwrite = nullptr;
  std::string error;  // why they could not be loaded
};

// Opens the library once (GADS_IMGCODECS_SONAME: the soname CMake found) and looks up
// both functions; the handle is never closed.
const Codecs& LoadCodecs() {
  static Codecs codecs;
  static std::once_flag once;
  std::call_once(once, [] {
    void* lib = dlopen(GADS_IMGCODECS_SONAME, RTLD_NOW | RTLD_LOCAL);
    if (lib == nullptr) {
      const char* why = dlerror();
      codecs.error = why != nullptr ? why : "dlopen failed";
      return;
    }
    codecs.imread = reinterpret_cast<ImreadFn>(dlsym(lib, kImreadSymbol));
    codecs.imwrite = reinterpret_cast<ImwriteFn>(dlsym(lib, kImwriteSymbol));
    if (codecs.imread == nullptr || codecs.imwrite == nullptr) {
      codecs.error = "cv::imread or cv::imwrite not found in it (another OpenCV ABI?)";
    }
  });
  GADS_THROW_UNLESS(codecs.error.empty(), "image files (.png, .tif, .exr) need "
                                              << GADS_IMGCODECS_SONAME
                                              << ", which could not be loaded: " << codecs.error);
  return codecs;
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, int flags) { return LoadCodecs().imread(path, flags); }

bool WriteImageFile(const std::string& path, const cv::Mat& image) {
  return LoadCodecs().imwrite(path, image, std::vector<int>());
}

}  // namespace gads
