#include "gads/core/image_codecs.h"

#include <dlfcn.h>

#include <algorithm>
#include <cctype>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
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
    // OpenCV reads its image size limit once, when the library is loaded;
    // make it GADS's (for TIFF, whose size GADS does not read itself).
    // Unless the user set it.
    setenv("OPENCV_IO_MAX_IMAGE_PIXELS", std::to_string(kMaxImagePixels).c_str(), /*overwrite=*/0);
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

// The decoders allocate by the size a header declares (OpenEXR 864 MB for a
// 1 KB file, found by tests/fuzz, depth_exr): refuse what GADS would never
// read before they see it.
void CheckImageSize(const std::string& path, std::int64_t width, std::int64_t height) {
  GADS_THROW_UNLESS(width >= 1 && height >= 1,
                    path << ": cannot decode image: corrupt header: size " << width << " x "
                         << height);
  // Each side first: the product of two 32-bit sides overflows.
  GADS_THROW_UNLESS(width <= kMaxImagePixels && height <= kMaxImagePixels &&
                        width * height <= kMaxImagePixels,
                    path << ": cannot decode image: " << width << " x " << height
                         << " pixels is more than the " << kMaxImagePixels
                         << " (8192 x 8192) GADS reads");
}

// libpng allocates what a chunk's length field declares before reading it:
// a 50-byte PNG whose tEXt chunk declared 1.9 GB made it allocate 1.9 GB
// (found by tests/fuzz, depth_png). Walks the chunk headers (after the
// signature, `in` positioned at byte 8) up to IEND: every length must fit
// in what is left of the file, as the PNG format requires.
void CheckPngChunkLengths(const std::string& path, std::ifstream* in) {
  in->seekg(0, std::ios::end);
  const std::int64_t size = static_cast<std::int64_t>(in->tellg());
  std::int64_t at = 8;
  while (at + 8 <= size) {
    unsigned char header[8];
    in->seekg(at);
    in->read(reinterpret_cast<char*>(header), 8);
    GADS_THROW_UNLESS(in->gcount() == 8, path << ": read error");
    const std::int64_t length = (std::int64_t(header[0]) << 24) | (std::int64_t(header[1]) << 16) |
                                (std::int64_t(header[2]) << 8) | header[3];
    std::string type;
    for (int i = 4; i < 8; ++i) {
      const unsigned char c = header[i];
      type += (c >= 0x20 && c < 0x7f) ? static_cast<char>(c) : '?';
    }
    const std::int64_t left = size - at - 12;  // after length, type and CRC
    GADS_THROW_UNLESS(length <= left,
                      path << ": cannot decode image: corrupt PNG: chunk '" << type << "' at byte "
                           << at << " declares " << length << " data bytes, only "
                           << std::max<std::int64_t>(left, 0) << " left in the file");
    if (at == 8) {  // IHDR comes first: width, height (big-endian) lead its 13 bytes
      GADS_THROW_UNLESS(type == "IHDR" && length == 13,
                        path << ": cannot decode image: corrupt PNG: the first chunk is '" << type
                             << "' of " << length << " bytes, not IHDR of 13");
      unsigned char size_be[8];
      in->read(reinterpret_cast<char*>(size_be), 8);
      GADS_THROW_UNLESS(in->gcount() == 8, path << ": read error");
      const auto be32 = [](const unsigned char* b) {
        return (std::int64_t(b[0]) << 24) | (std::int64_t(b[1]) << 16) |
               (std::int64_t(b[2]) << 8) | b[3];
      };
      CheckImageSize(path, be32(size_be), be32(size_be + 4));
    }
    if (type == "IEND") return;
    at += 12 + length;
  }
}

// OpenEXR allocates what an attribute's size field declares before reading
// it: a 1 KB file declaring a 1.6 GB attribute made it allocate 1.6 GB
// (found by tests/fuzz, depth_exr). But it reads the standard types by
// their layout, not by the declared size, so a wrong size on one of them
// makes it read the following attributes from elsewhere. Walks the
// attribute list of every header (after magic and version, `in` at byte 8)
// as OpenEXR does: every declared size fits in the file, fixed-size types
// declare their size, a channel list and a preview fill theirs exactly.
void CheckExrHeaders(const std::string& path, std::ifstream* in, std::uint32_t version) {
  static const std::map<std::string, std::int64_t> kFixedSizes = {
      {"box2i", 16}, {"box2f", 16}, {"chromaticities", 32}, {"compression", 1},
      {"deepImageState", 1}, {"double", 8}, {"envmap", 1}, {"float", 4}, {"int", 4},
      {"keycode", 28}, {"lineOrder", 1}, {"m33f", 36}, {"m33d", 72}, {"m44f", 64},
      {"m44d", 128}, {"rational", 8}, {"tiledesc", 9}, {"timecode", 8}, {"v2i", 8},
      {"v2f", 8}, {"v2d", 16}, {"v3i", 12}, {"v3f", 12}, {"v3d", 24}};
  in->seekg(0, std::ios::end);
  const std::int64_t size = static_cast<std::int64_t>(in->tellg());
  in->seekg(8);
  const bool multipart = (version & 0x1000) != 0;
  const std::size_t max_name = (version & 0x400) != 0 ? 255 : 31;
  const auto corrupt = [&](const std::string& what) {
    GADS_THROW(path << ": cannot decode image: corrupt OpenEXR header: " << what);
  };
  // A NUL-terminated name of at most max_name characters from `next`.
  const auto read_name = [&](const auto& next, std::string* out) {
    out->clear();
    int c;
    while ((c = next()) >= 0) {
      if (c == 0) return true;
      if (out->size() == max_name) return false;
      out->push_back(static_cast<char>(c));
    }
    return false;
  };
  const auto file_byte = [&]() { return in->get(); };
  const auto le32 = [](const unsigned char* b) {
    return std::uint32_t(b[0]) | (std::uint32_t(b[1]) << 8) | (std::uint32_t(b[2]) << 16) |
           (std::uint32_t(b[3]) << 24);
  };
  for (int header = 0;; ++header) {
    for (int attribute = 0;; ++attribute) {
      std::string name, type;
      if (!read_name(file_byte, &name)) corrupt("an attribute name is unterminated or too long");
      if (name.empty()) {
        if (attribute == 0 && header > 0) return;  // the empty header ending a multipart list
        break;
      }
      if (!read_name(file_byte, &type)) {
        corrupt("the type of attribute '" + name + "' is unterminated or too long");
      }
      unsigned char b[4];
      if (!in->read(reinterpret_cast<char*>(b), 4)) corrupt("attribute '" + name + "' has no size");
      const std::int64_t declared = static_cast<std::int32_t>(le32(b));
      const std::int64_t left = size - static_cast<std::int64_t>(in->tellg());
      const auto printable = [](std::string t) {
        for (char& c : t) {
          if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
        }
        return t;
      };
      const std::string what = "attribute '" + printable(name) + "' (" + printable(type) +
                               ") declares " + std::to_string(declared) + " bytes";
      if (declared < 0 || declared > left) {
        corrupt(what + ", only " + std::to_string(left) + " left in the file");
      }
      const auto fixed = kFixedSizes.find(type);
      if (fixed != kFixedSizes.end() && declared != fixed->second) {
        corrupt(what + "; the type has " + std::to_string(fixed->second));
      }
      if (name == "dataWindow" && type == "box2i") {  // xMin, yMin, xMax, yMax
        unsigned char box[16];
        in->read(reinterpret_cast<char*>(box), 16);
        const auto i32 = [&](int k) { return std::int64_t(static_cast<std::int32_t>(le32(box + 4 * k))); };
        CheckImageSize(path, i32(2) - i32(0) + 1, i32(3) - i32(1) + 1);
      } else if (type == "chlist" || type == "preview") {
        std::string value(static_cast<std::size_t>(declared), '\0');
        in->read(value.data(), declared);
        const auto* v = reinterpret_cast<const unsigned char*>(value.data());
        if (type == "preview") {  // width, height, then 4 bytes a pixel
          // Both 32-bit: the product fits in 64 unsigned bits.
          const std::uint64_t pixels = declared >= 8 ? std::uint64_t(le32(v)) * le32(v + 4) : 0;
          if (declared < 8 || (declared - 8) % 4 != 0 ||
              pixels != static_cast<std::uint64_t>(declared - 8) / 4) {
            corrupt(what + ", not 8 + 4 x its width x height");
          }
        } else {  // channels: name, 16 bytes; an empty name ends the list
          std::size_t at = 0;
          const auto value_byte = [&]() { return at < value.size() ? int(v[at++]) : -1; };
          std::string channel;
          while (true) {
            if (!read_name(value_byte, &channel)) corrupt(what + " that its channels overrun");
            if (channel.empty()) break;
            if (value.size() - at < 16) corrupt(what + " that its channels overrun");
            at += 16;
          }
          if (at != value.size()) corrupt(what + ", more than its channels take");
        }
      } else {
        in->seekg(declared, std::ios::cur);
      }
    }
    if (!multipart) return;
  }
}

// cv::imread picks its decoder by the file's content, not its name, and
// Debian's OpenCV has many more than GADS reads (GDCM's DICOM, GDAL, JPEG
// 2000, PFM, ...); GDCM aborts the process on an assertion for a few bytes
// with "DICM" at offset 128 (found by tests/fuzz, depth_png). So a file is
// decoded only when its name says PNG, TIFF or OpenEXR and its first bytes
// are that format's signature.
void CheckSignature(const std::string& path) {
  std::string ext;
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot != std::string::npos && (slash == std::string::npos || dot > slash)) {
    ext = path.substr(dot);
    for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  struct Format {
    const char* name;
    std::vector<std::string> signatures;
  };
  Format format;
  if (ext == ".png") {
    format = {"a PNG file (no PNG signature)", {std::string("\x89PNG\r\n\x1a\n", 8)}};
  } else if (ext == ".tif" || ext == ".tiff") {
    format = {"a TIFF file (no TIFF header II*\\0, MM\\0*, or BigTIFF's)",
              {std::string("II*\0", 4), std::string("MM\0*", 4), std::string("II+\0", 4),
               std::string("MM\0+", 4)}};
  } else if (ext == ".exr") {
    format = {"an OpenEXR file (no OpenEXR magic number)", {std::string("v/1\x01", 4)}};
  } else {
    GADS_THROW(path << ": cannot decode image: extension '" << ext
                    << "' is not .png, .tif, .tiff or .exr");
  }
  std::ifstream in(path, std::ios::binary);
  GADS_THROW_UNLESS(in.good(), path << ": cannot open file for reading");
  char head[8] = {};
  in.read(head, sizeof head);
  const std::size_t n = static_cast<std::size_t>(in.gcount());
  for (const std::string& signature : format.signatures) {
    if (n >= signature.size() && std::memcmp(head, signature.data(), signature.size()) == 0) {
      if (ext == ".png") CheckPngChunkLengths(path, &in);
      if (ext == ".exr") {
        const std::uint32_t version = std::uint32_t(static_cast<unsigned char>(head[4])) |
                                      (std::uint32_t(static_cast<unsigned char>(head[5])) << 8) |
                                      (std::uint32_t(static_cast<unsigned char>(head[6])) << 16) |
                                      (std::uint32_t(static_cast<unsigned char>(head[7])) << 24);
        CheckExrHeaders(path, &in, version);
      }
      return;
    }
  }
  GADS_THROW(path << ": cannot decode image: not " << format.name);
}

}  // namespace

cv::Mat ReadImageFile(const std::string& path, int flags) {
  CheckSignature(path);
  return LoadCodecs().imread(path, flags);
}

bool WriteImageFile(const std::string& path, const cv::Mat& image) {
  return LoadCodecs().imwrite(path, image, std::vector<int>());
}

}  // namespace gads
