#include "gads/core/depth_io.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <limits>
#include <mutex>
#include <optional>
#include <sstream>
#include <vector>

#include <Eigen/SVD>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>  // flag constants only; the library is loaded lazily
#include <yaml-cpp/yaml.h>

#include "gads/core/check.h"
#include "gads/core/image_codecs.h"
#include "gads/core/validate.h"

namespace gads {
namespace {

// ---------------------------------------------------------------- helpers --

std::string LowerExtension(const std::string& path) {
  const std::size_t slash = path.find_last_of('/');
  const std::size_t dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash)) return "";
  std::string ext = path.substr(dot);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext;
}

// Throws unless `path` names something that can be read as a file.
void CheckReadableFile(const std::string& path) {
  std::error_code ec;
  GADS_THROW_UNLESS(!std::filesystem::is_directory(path, ec),
                    path << ": is a directory; expected a file");
  GADS_THROW_UNLESS(std::filesystem::exists(path, ec),
                    path << ": cannot open file for reading (no such file)");
}

std::string ReadWholeFile(const std::string& path) {
  CheckReadableFile(path);
  std::ifstream in(path, std::ios::binary);
  GADS_THROW_UNLESS(in.good(), path << ": cannot open file for reading");
  std::ostringstream bytes;
  bytes << in.rdbuf();
  GADS_THROW_UNLESS(!in.bad(), path << ": read error");
  return bytes.str();
}

bool FileExists(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return in.good();
}

// cv::Exception::what() spans several lines; keep its short message.
std::string OneLine(const cv::Exception& e) {
  std::string s = e.err.empty() ? std::string(e.what()) : e.err;
  for (char& c : s) {
    if (c == '\n' || c == '\r') c = ' ';
  }
  while (!s.empty() && s.back() == ' ') s.pop_back();
  return s;
}

// OpenCV reads OPENCV_IO_ENABLE_OPENEXR once, at its first use of the EXR
// codec. Enable it unless the user set it (to anything) beforehand.
void EnableOpenExrOnce() {
  static std::once_flag once;
  std::call_once(once, [] { setenv("OPENCV_IO_ENABLE_OPENEXR", "1", /*overwrite=*/0); });
}

std::string DescribeMatType(const cv::Mat& m) {
  std::ostringstream s;
  switch (m.depth()) {
    case CV_8U: s << "8-bit unsigned"; break;
    case CV_8S: s << "8-bit signed"; break;
    case CV_16U: s << "16-bit unsigned"; break;
    case CV_16S: s << "16-bit signed"; break;
    case CV_32S: s << "32-bit integer"; break;
    case CV_32F: s << "32-bit float"; break;
    case CV_64F: s << "64-bit float"; break;
    default: s << "depth code " << m.depth(); break;
  }
  s << ", " << m.channels() << (m.channels() == 1 ? " channel" : " channels");
  return s.str();
}

cv::Mat ImreadOrThrow(const std::string& path) {
  CheckReadableFile(path);
  GADS_THROW_UNLESS(FileExists(path), path << ": cannot open file for reading");
  EnableOpenExrOnce();
  cv::Mat image;
  try {
    image = ReadImageFile(path, cv::IMREAD_UNCHANGED | cv::IMREAD_ANYDEPTH);
  } catch (const cv::Exception& e) {
    GADS_THROW(path << ": cannot decode image: " << OneLine(e));
  }
  GADS_THROW_UNLESS(!image.empty(), path << ": cannot decode image (corrupt file or "
                                            "unsupported encoding)");
  return image;
}

// Little-endian loads that work on any host byte order.
std::uint64_t LoadLE(const unsigned char* p, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

constexpr double kMaxPlausibleMedianDepth = 20.0;  // [m], LooksLikeMillimetres

// Throws InputError when the depths read from `name` look like millimetres.
void CheckDepthUnits(const cv::Mat& depth_m, const DepthReadOptions& options,
                     const std::string& name) {
  // A median ten times too far (5 to 30 m) may be a far scene: AnalyzeScene's no_table message
  // carries that hint; the clearer mistakes are refused here.
  const std::optional<DepthUnitMistake> mistake = GuessDepthUnitMistake(depth_m, options.range);
  if (mistake && mistake->factor != 0.1) {
    GADS_THROW(name << ": " << DepthUnitHint(*mistake, options.millimetre_fix));
  }
}

// ------------------------------------------------------------ .npy header --

// A tiny parser for the Python dict literal of a .npy header, e.g.
//   {'descr': '<f4', 'fortran_order': False, 'shape': (480, 640, 1), }
struct NpyHeader {
  bool has_descr = false, has_fortran = false, has_shape = false;
  std::string descr;
  bool fortran_order = false;
  std::vector<std::uint64_t> shape;
};

class NpyHeaderParser {
 public:
  NpyHeaderParser(const std::string& text, const std::string& name)
      : s_(text), name_(name) {}

  NpyHeader Parse() {
    NpyHeader h;
    SkipSpace();
    Expect('{', "the header dict to start with '{'");
    while (true) {
      SkipSpace();
      if (Peek() == '}') {
        ++i_;
        break;
      }
      const std::string key = ParseString("a quoted key");
      SkipSpace();
      Expect(':', "':' after key '" + key + "'");
      SkipSpace();
      if (key == "descr") {
        GADS_THROW_UNLESS(Peek() == '\'' || Peek() == '"',
                          name_ << ": header field 'descr' is not a simple dtype string "
                                   "(structured dtypes are not supported); expected '<f4', "
                                   "'<f8' or '<u2'");
        h.descr = ParseString("a dtype string for 'descr'");
        h.has_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = ParseBool("fortran_order");
        h.has_fortran = true;
      } else if (key == "shape") {
        h.shape = ParseShape();
        h.has_shape = true;
      } else {
        Fail("unknown header key '" + key + "'; expected only 'descr', 'fortran_order', "
             "'shape'");
      }
      SkipSpace();
      if (Peek() == ',') {
        ++i_;
      } else if (Peek() != '}') {
        Fail("expected ',' or '}' after the value of '" + key + "'");
      }
    }
    SkipSpace();
    GADS_THROW_UNLESS(i_ == s_.size(), name_ << ": malformed .npy header: unexpected text "
                                                "after the header dict");
    GADS_THROW_UNLESS(h.has_descr, name_ << ": malformed .npy header: missing key 'descr'");
    GADS_THROW_UNLESS(h.has_fortran,
                      name_ << ": malformed .npy header: missing key 'fortran_order'");
    GADS_THROW_UNLESS(h.has_shape, name_ << ": malformed .npy header: missing key 'shape'");
    return h;
  }

 private:
  [[noreturn]] void Fail(const std::string& what) const {
    GADS_THROW(name_ << ": malformed .npy header at character " << i_ << ": " << what);
  }
  char Peek() const { return i_ < s_.size() ? s_[i_] : '\0'; }
  void SkipSpace() {
    while (i_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[i_]))) ++i_;
  }
  void Expect(char c, const std::string& what) {
    if (Peek() != c) Fail("expected " + what);
    ++i_;
  }
  std::string ParseString(const std::string& what) {
    const char quote = Peek();
    if (quote != '\'' && quote != '"') Fail("expected " + what);
    ++i_;
    const std::size_t end = s_.find(quote, i_);
    if (end == std::string::npos) Fail("unterminated string");
    std::string out = s_.substr(i_, end - i_);
    i_ = end + 1;
    return out;
  }
  bool ParseBool(const std::string& key) {
    if (s_.compare(i_, 4, "True") == 0) {
      i_ += 4;
      return true;
    }
    if (s_.compare(i_, 5, "False") == 0) {
      i_ += 5;
      return false;
    }
    Fail("expected True or False for '" + key + "'");
  }
  std::vector<std::uint64_t> ParseShape() {
    Expect('(', "a tuple '(...)' for 'shape'");
    std::vector<std::uint64_t> dims;
    while (true) {
      SkipSpace();
      if (Peek() == ')') {
        ++i_;
        break;
      }
      if (!std::isdigit(static_cast<unsigned char>(Peek()))) {
        Fail("expected a non-negative integer in 'shape'");
      }
      std::uint64_t v = 0;
      while (std::isdigit(static_cast<unsigned char>(Peek()))) {
        const std::uint64_t digit = static_cast<std::uint64_t>(Peek() - '0');
        if (v > (std::numeric_limits<std::uint64_t>::max() - digit) / 10) {
          Fail("dimension in 'shape' is too large");
        }
        v = v * 10 + digit;
        ++i_;
      }
      // Python 2 numpy wrote long integers as e.g. 480L.
      if (Peek() == 'L') ++i_;
      dims.push_back(v);
      SkipSpace();
      if (Peek() == ',') {
        ++i_;
      } else if (Peek() != ')') {
        Fail("expected ',' or ')' in 'shape'");
      }
    }
    return dims;
  }

  const std::string& s_;
  const std::string& name_;
  std::size_t i_ = 0;
};

std::string ShapeString(const std::vector<std::uint64_t>& shape) {
  std::ostringstream s;
  s << "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i) s << ", ";
    s << shape[i];
  }
  if (shape.size() == 1) s << ",";
  s << ")";
  return s.str();
}

// --------------------------------------------------------------- JSON read --

using Json = nlohmann::json;

// "line L, column C" of the byte at 0-based offset `byte` of `text` (both
// 1-based; a column counts bytes).
std::string LineColumn(const std::string& text, std::size_t byte) {
  byte = std::min(byte, text.size());
  std::size_t line = 1, line_start = 0;
  for (std::size_t i = 0; i < byte; ++i) {
    if (text[i] == '\n') ++line, line_start = i + 1;
  }
  return "line " + std::to_string(line) + ", column " + std::to_string(byte - line_start + 1);
}

// nlohmann's parse error text without its "[json.exception...] parse error
// at line L, column C: " prefix (we print our own position).
std::string ParseErrorReason(const Json::parse_error& e) {
  std::string what = e.what();
  const std::size_t colon = what.find(": ");
  if (what.rfind("[json.exception", 0) == 0 && colon != std::string::npos) {
    what = what.substr(colon + 2);
  }
  return what;
}

// Parses `text` (a file's bytes; `path` names it) as one JSON object.
// Syntax errors name the line and column.
Json ParseJsonObject(const std::string& text, const std::string& path) {
  std::size_t first = 0;
  while (first < text.size() && std::isspace(static_cast<unsigned char>(text[first]))) ++first;
  GADS_THROW_UNLESS(first < text.size(), path << ": file is empty; expected a JSON object");
  GADS_THROW_UNLESS(text[first] == '{', path << ": expected a JSON object starting with '{' at "
                                               << LineColumn(text, first));
  Json j;
  try {
    j = Json::parse(text);
  } catch (const Json::parse_error& e) {
    // e.byte: 1-based index of the byte that could not be read.
    const std::size_t at = e.byte > 0 ? static_cast<std::size_t>(e.byte) - 1 : 0;
    GADS_THROW(path << ": invalid JSON at " << LineColumn(text, at) << ": "
                    << ParseErrorReason(e));
  } catch (const Json::exception& e) {
    // A number out of range (1e400) and the like: still the file's fault.
    std::string what = e.what();  // "[json.exception.out_of_range.406] number overflow ..."
    const std::size_t end = what.rfind("[json.exception", 0) == 0 ? what.find("] ") : std::string::npos;
    if (end != std::string::npos) what = what.substr(end + 2);
    GADS_THROW(path << ": invalid JSON: " << what);
  }
  GADS_THROW_UNLESS(j.is_object(), path << ": expected a JSON object at the top level");
  return j;
}

// The member `key` of `object`, or nullptr when absent.
const Json* Member(const Json& object, const std::string& key) {
  const auto it = object.find(key);
  return it == object.end() ? nullptr : &*it;
}

// A finite number; `what` names it ("key 'fx'", "key 'K' element 3").
double NumberValue(const Json& node, const std::string& path, const std::string& what) {
  GADS_THROW_UNLESS(node.is_number(), path << ": " << what << " must be a number, got "
                                           << node.type_name());
  const double v = node.get<double>();
  GADS_THROW_UNLESS(std::isfinite(v), path << ": " << what << " must be finite");
  return v;
}

double NumberField(const Json& object, const std::string& path, const std::string& key) {
  const Json* node = Member(object, key);
  GADS_THROW_UNLESS(node != nullptr, path << ": missing key '" << key << "'");
  return NumberValue(*node, path, "key '" + key + "'");
}

int IntField(const Json& object, const std::string& path, const std::string& key) {
  const double v = NumberField(object, path, key);
  GADS_THROW_UNLESS(v == std::floor(v) && std::abs(v) < 1e9,
                    path << ": key '" << key << "' = " << v << " must be an integer");
  return static_cast<int>(v);
}

// A list of `expected` finite numbers (any length when expected == 0).
std::vector<double> NumberList(const Json* node, const std::string& path,
                               const std::string& key, std::size_t expected) {
  GADS_THROW_UNLESS(node != nullptr, path << ": missing key '" << key << "'");
  if (expected > 0) {
    GADS_THROW_UNLESS(node->is_array() && node->size() == expected,
                      path << ": key '" << key << "' must be a list of " << expected
                           << " numbers");
  } else {
    GADS_THROW_UNLESS(node->is_array(), path << ": key '" << key << "' must be a list of numbers");
  }
  std::vector<double> out;
  for (std::size_t i = 0; i < node->size(); ++i) {
    out.push_back(NumberValue((*node)[i], path,
                              "key '" + key + "' element " + std::to_string(i)));
  }
  return out;
}

// --------------------------------------------------------------- JSON write --

// The shortest decimal form that reads back as exactly `v`.
std::string ExactNumber(double v) {
  for (int precision = 15; precision <= 17; ++precision) {
    std::ostringstream s;
    s << std::setprecision(precision) << v;
    if (precision == 17 || std::strtod(s.str().c_str(), nullptr) == v) return s.str();
  }
  return "0";  // unreachable
}

void WriteTextFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  GADS_THROW_UNLESS(out.good(), path << ": cannot open file for writing");
  out << text;
  out.close();
  GADS_THROW_UNLESS(!out.fail(), path << ": write error");
}

// ---------------------------------------------------------------- poses --

constexpr double kRigidTolerance = 1e-4;

// Checks that R is a rotation up to `kRigidTolerance` (files print a few
// decimals) and returns the nearest exact rotation (SVD projection).
Eigen::Matrix3d CheckedRotation(const Eigen::Matrix3d& R, const std::string& path,
                                const std::string& what) {
  GADS_THROW_UNLESS(R.allFinite(), path << ": " << what << " has non-finite entries");
  GADS_THROW_UNLESS(R.determinant() > 0,
                    path << ": " << what << " has determinant " << R.determinant()
                         << " (a reflection); expected a rotation (det = +1)");
  Pose X = Pose::Identity();
  X.linear() = R;
  const double err = (R * R.transpose() - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  GADS_THROW_UNLESS(IsRigid(X, kRigidTolerance),
                    path << ": " << what << " is not a rotation: max |R R^T - I| = " << err
                         << ", det = " << R.determinant() << " (tolerance "
                         << kRigidTolerance << ")");
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(R, Eigen::ComputeFullU | Eigen::ComputeFullV);
  return svd.matrixU() * svd.matrixV().transpose();
}

std::vector<double> ParseNumbersLine(const std::string& line, const std::string& path,
                                     int line_no, const std::string& what) {
  std::istringstream in(line);
  std::vector<double> values;
  std::string token;
  while (in >> token) {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    GADS_THROW_UNLESS(end != token.c_str() && *end == '\0' && std::isfinite(v),
                      path << ": line " << line_no << " (" << what << "): '" << token
                           << "' is not a finite number");
    values.push_back(v);
  }
  GADS_THROW_UNLESS(values.size() == 3, path << ": line " << line_no << " (" << what
                                             << "): expected 3 numbers, got "
                                             << values.size());
  return values;
}

// Berkeley (autolab_core RigidTransform) .tf text: from-frame, to-frame,
// translation, three rotation rows. It stores T_to_from: p_to = R p_from + t.
Pose ParseBerkeleyTf(const std::string& text, const std::string& path) {
  std::vector<std::string> lines;
  std::vector<int> line_numbers;
  std::istringstream in(text);
  std::string line;
  int no = 0;
  while (std::getline(in, line)) {
    ++no;
    const auto first = line.find_first_not_of(" \t\r");
    if (first == std::string::npos) continue;
    const auto last = line.find_last_not_of(" \t\r");
    lines.push_back(line.substr(first, last - first + 1));
    line_numbers.push_back(no);
  }
  GADS_THROW_UNLESS(lines.size() == 6,
                    path << ": Berkeley .tf needs 6 non-empty lines (from-frame, to-frame, "
                            "translation, 3 rotation rows), got "
                         << lines.size());
  for (int i = 0; i < 2; ++i) {
    GADS_THROW_UNLESS(lines[i].find_first_of(" \t") == std::string::npos,
                      path << ": line " << line_numbers[i] << " ("
                           << (i == 0 ? "from-frame" : "to-frame")
                           << "): expected a single frame name, got '" << lines[i] << "'");
  }
  const std::string from = lines[0], to = lines[1];
  const std::vector<double> t = ParseNumbersLine(lines[2], path, line_numbers[2], "translation");
  Eigen::Matrix3d R;
  for (int r = 0; r < 3; ++r) {
    const std::vector<double> row = ParseNumbersLine(
        lines[3 + r], path, line_numbers[3 + r], "rotation row " + std::to_string(r + 1));
    R.row(r) << row[0], row[1], row[2];
  }
  Pose X_to_from = Pose::Identity();
  X_to_from.linear() = CheckedRotation(R, path, "rotation");
  X_to_from.translation() << t[0], t[1], t[2];
  // The file maps from-frame points into the to-frame. The reader returns the
  // camera's pose in the world: when the file goes the other way (from
  // "world" to the camera), invert it.
  if (from == "world" && to != "world") return X_to_from.inverse(Eigen::Isometry);
  return X_to_from;
}

// The position of a JSON pose: 'position' (what gads writes) or
// 'translation' (its older name); both must agree when both are given.
Eigen::Vector3d JsonPosition(const Json& j, const std::string& path) {
  const Json* position = Member(j, "position");
  const Json* translation = Member(j, "translation");
  std::optional<Eigen::Vector3d> p, t;
  if (position != nullptr) {
    const std::vector<double> v = NumberList(position, path, "position", 3);
    p = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  if (translation != nullptr) {
    const std::vector<double> v = NumberList(translation, path, "translation", 3);
    t = Eigen::Vector3d(v[0], v[1], v[2]);
  }
  GADS_THROW_UNLESS(p || t, path << ": missing key 'position' (or its synonym 'translation') "
                                    "beside 'quaternion_wxyz'");
  GADS_THROW_UNLESS(!(p && t) || *p == *t,
                    path << ": keys 'position' and 'translation' are synonyms but differ (["
                         << p->x() << ", " << p->y() << ", " << p->z() << "] vs [" << t->x()
                         << ", " << t->y() << ", " << t->z() << "]); give only one");
  return p ? *p : *t;
}

Pose ParseJsonPose(const std::string& text, const std::string& path) {
  const Json j = ParseJsonObject(text, path);
  const Json* matrix = Member(j, "matrix");
  const Json* quaternion = Member(j, "quaternion_wxyz");
  const bool has_tq = quaternion != nullptr || Member(j, "position") != nullptr ||
                      Member(j, "translation") != nullptr;
  GADS_THROW_UNLESS(!(matrix != nullptr && has_tq),
                    path << ": has both 'matrix' and 'position'/'translation'/'quaternion_wxyz'; "
                            "expected exactly one form");
  GADS_THROW_UNLESS(matrix != nullptr || has_tq || Member(j, "viewpoint") == nullptr,
                    path << ": this looks like a plan JSON (it has 'viewpoint' but no pose keys); "
                            "a camera pose is one pose object: save the plan's viewpoint alone "
                            "(e.g. jq .viewpoint plan.json > viewpoint.json)");
  GADS_THROW_UNLESS(matrix != nullptr || has_tq,
                    path << ": missing key 'position' + 'quaternion_wxyz' (or 'matrix'); "
                            "expected {\"position\": [x, y, z], \"quaternion_wxyz\": [w, x, y, z]}");
  Pose X = Pose::Identity();
  if (matrix != nullptr) {
    GADS_THROW_UNLESS(matrix->is_array() && matrix->size() == 4,
                      path << ": key 'matrix' must be a list of 4 rows of 4 numbers");
    Eigen::Matrix4d M;
    for (int r = 0; r < 4; ++r) {
      const std::vector<double> row = NumberList(&(*matrix)[static_cast<std::size_t>(r)], path,
                                                 "matrix[" + std::to_string(r) + "]", 4);
      for (int c = 0; c < 4; ++c) M(r, c) = row[static_cast<std::size_t>(c)];
    }
    const double bottom_err = (M.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff();
    GADS_THROW_UNLESS(bottom_err <= 1e-9, path << ": key 'matrix' row 3 must be [0, 0, 0, 1]");
    X.linear() = CheckedRotation(M.topLeftCorner<3, 3>(), path, "key 'matrix' rotation part");
    X.translation() = M.topRightCorner<3, 1>();
    return X;
  }
  const Eigen::Vector3d t = JsonPosition(j, path);
  const std::vector<double> q = NumberList(quaternion, path, "quaternion_wxyz", 4);
  const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  GADS_THROW_UNLESS(std::abs(norm - 1.0) <= 1e-3,
                    path << ": key 'quaternion_wxyz' has norm " << norm
                         << "; expected a unit quaternion [w, x, y, z] (|q| = 1 within 1e-3)");
  return MakePose(t, Eigen::Quaterniond(q[0], q[1], q[2], q[3]));
}

// ------------------------------------------------------------ intrinsics --

// A YAML scalar as JSON: a number when the whole text reads as one, true /
// false, null, else a string.
Json YamlToJson(const YAML::Node& node) {
  switch (node.Type()) {
    case YAML::NodeType::Map: {
      Json out = Json::object();
      for (const auto& item : node) out[item.first.as<std::string>()] = YamlToJson(item.second);
      return out;
    }
    case YAML::NodeType::Sequence: {
      Json out = Json::array();
      for (const auto& item : node) out.push_back(YamlToJson(item));
      return out;
    }
    case YAML::NodeType::Scalar: {
      const std::string& text = node.Scalar();
      if (node.Tag() != "!" && !text.empty()) {  // "!": a quoted string
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (end != text.c_str() && *end == '\0') return v;
        if (text == "true" || text == "True") return true;
        if (text == "false" || text == "False") return false;
      }
      return text;
    }
    default:
      return nullptr;
  }
}

// Parses a YAML mapping (a ROS camera_info file) into JSON; syntax errors
// name the line and column.
Json ParseYamlObject(const std::string& text, const std::string& path) {
  try {
    const YAML::Node root = YAML::Load(text);
    GADS_THROW_UNLESS(root.IsMap(), path << ": expected a YAML mapping (ROS camera_info: "
                                            "image_width, image_height, camera_matrix, ...)");
    return YamlToJson(root);
  } catch (const YAML::Exception& e) {
    if (e.mark.is_null()) GADS_THROW(path << ": invalid YAML: " << e.msg);
    GADS_THROW(path << ": invalid YAML at line " << e.mark.line + 1 << ", column "
                    << e.mark.column + 1 << ": " << e.msg);
  }
}

// The 3x3 camera matrix in `node`: 9 numbers row-major, or 3 rows of 3.
Eigen::Matrix3d Matrix3(const Json* node, const std::string& path, const std::string& key) {
  GADS_THROW_UNLESS(node != nullptr, path << ": missing key '" << key << "'");
  std::vector<double> v;
  if (node->is_array() && node->size() == 3 && (*node)[0].is_array()) {
    for (std::size_t r = 0; r < 3; ++r) {
      const std::vector<double> row =
          NumberList(&(*node)[r], path, key + "[" + std::to_string(r) + "]", 3);
      v.insert(v.end(), row.begin(), row.end());
    }
  } else {
    GADS_THROW_UNLESS(node->is_array() && node->size() == 9,
                      path << ": key '" << key << "' must be 3 rows of 3 numbers "
                              "[[fx, 0, cx], [0, fy, cy], [0, 0, 1]] or 9 numbers row-major");
    v = NumberList(node, path, key, 9);
  }
  Eigen::Matrix3d K;
  K << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return K;
}

// fx, fy, cx, cy of a pinhole K = [[fx, 0, cx], [0, fy, cy], [0, 0, 1]].
void SetFromK(const Eigen::Matrix3d& K, const std::string& path, const std::string& key,
              CameraIntrinsics* k) {
  GADS_THROW_UNLESS(K(0, 1) == 0.0, path << ": key '" << key << "' has skew K[0][1] = " << K(0, 1)
                                         << "; expected 0 (GADS's pinhole model has no skew)");
  GADS_THROW_UNLESS(K(1, 0) == 0.0 && K(2, 0) == 0.0 && K(2, 1) == 0.0 &&
                        std::abs(K(2, 2) - 1.0) <= 1e-9,
                    path << ": key '" << key << "' must have the form [[fx, 0, cx], [0, fy, cy], "
                            "[0, 0, 1]]; got rows 2-3 [" << K(1, 0) << ", " << K(1, 1) << ", "
                         << K(1, 2) << "], [" << K(2, 0) << ", " << K(2, 1) << ", " << K(2, 2)
                         << "]");
  k->fx = K(0, 0);
  k->fy = K(1, 1);
  k->cx = K(0, 2);
  k->cy = K(1, 2);
}

// Accepts distortion coefficients only when all are zero: GADS back-projects
// with the pinhole model, so a distorted depth image needs rectifying first.
void CheckNoDistortion(const std::vector<double>& d, const std::string& path,
                       const std::string& key, const std::string& model) {
  bool zero = true;
  for (const double v : d) zero = zero && v == 0.0;
  if (zero) return;
  std::ostringstream list;
  for (std::size_t i = 0; i < d.size(); ++i) list << (i ? ", " : "") << d[i];
  GADS_THROW(path << ": key '" << key << "' has non-zero distortion coefficients [" << list.str()
                  << "]" << (model.empty() ? "" : " (" + model + ")")
                  << "; GADS needs a rectified depth image (D = 0): use the camera's rectified "
                     "(registered) depth stream or undistort the depth with nearest-neighbour "
                     "interpolation, and give the intrinsics of the rectified image");
}

std::string StringField(const Json& j, const std::string& key) {
  const Json* node = Member(j, key);
  return node != nullptr && node->is_string() ? node->get<std::string>() : std::string();
}

// ROS camera_info (camera_calibration_parsers YAML, or the same as JSON):
// image_width, image_height, camera_matrix {rows, cols, data},
// distortion_coefficients {rows, cols, data}, ...
CameraIntrinsics CameraInfoYamlIntrinsics(const Json& j, const std::string& path) {
  CameraIntrinsics k;
  k.width = IntField(j, path, "image_width");
  k.height = IntField(j, path, "image_height");
  const Json& cm = j["camera_matrix"];
  GADS_THROW_UNLESS(cm.is_object(), path << ": key 'camera_matrix' must be a mapping with "
                                            "rows: 3, cols: 3, data: [9 numbers]");
  for (const char* dim : {"rows", "cols"}) {
    const Json* n = Member(cm, dim);
    GADS_THROW_UNLESS(n == nullptr || (n->is_number() && n->get<double>() == 3.0),
                      path << ": key 'camera_matrix." << dim << "' must be 3");
  }
  SetFromK(Matrix3(Member(cm, "data"), path, "camera_matrix.data"), path, "camera_matrix.data",
           &k);
  if (const Json* dc = Member(j, "distortion_coefficients")) {
    GADS_THROW_UNLESS(dc->is_object(), path << ": key 'distortion_coefficients' must be a "
                                               "mapping with rows, cols, data");
    CheckNoDistortion(NumberList(Member(*dc, "data"), path, "distortion_coefficients.data", 0),
                      path, "distortion_coefficients.data", StringField(j, "distortion_model"));
  }
  return k;
}

// A K-matrix JSON {"K": [[fx,0,cx],[0,fy,cy],[0,0,1]], "width", "height",
// "D"} or a ROS CameraInfo message as JSON {"width", "height", "K": [9],
// "D": [...], ...} (ROS 2: lower-case k, d).
CameraIntrinsics KMatrixIntrinsics(const Json& j, const std::string& path) {
  CameraIntrinsics k;
  const std::string K = Member(j, "K") != nullptr ? "K" : "k";
  const std::string D = Member(j, "D") != nullptr ? "D" : "d";
  SetFromK(Matrix3(Member(j, K), path, K), path, K, &k);
  k.width = IntField(j, path, "width");
  k.height = IntField(j, path, "height");
  if (const Json* d = Member(j, D)) {
    CheckNoDistortion(NumberList(d, path, D, 0), path, D, StringField(j, "distortion_model"));
  }
  return k;
}

}  // namespace

// ---------------------------------------------------------------- options --

bool DepthReadOptions::IsValid(std::string* error) const {
  Checker c(error);
  c.Positive("png_scale", png_scale);
  c.Positive("npy_uint16_scale", npy_uint16_scale);
  c.Positive("float_scale", float_scale);
  c.Nested("range.", range);
  return c.ok();
}

// ------------------------------------------------------------------ depth --

namespace {
std::optional<double> MedianDepth(const cv::Mat& depth_m);
}  // namespace

std::optional<double> LooksLikeMillimetres(const cv::Mat& depth_m, const DepthRange& range) {
  const std::optional<double> found = MedianDepth(depth_m);
  if (!found) return std::nullopt;
  const double median = *found;
  if (median > std::max(kMaxPlausibleMedianDepth, range.z_max)) return median;
  return std::nullopt;
}

namespace {

// The median of the finite positive values of an evenly spaced subsample of 16k to 32k pixels
// (enough for a median).
std::optional<double> MedianDepth(const cv::Mat& depth_m) {
  if (depth_m.empty() || depth_m.type() != CV_32FC1) return std::nullopt;
  const std::size_t total = depth_m.total();
  const std::size_t stride = std::max<std::size_t>(1, total / 16384);
  std::vector<float> values;
  values.reserve(total / stride + 1);
  const std::size_t cols = static_cast<std::size_t>(depth_m.cols);
  for (std::size_t i = 0; i < total; i += stride) {
    const float z = depth_m.ptr<float>(static_cast<int>(i / cols))[i % cols];
    if (std::isfinite(z) && z > 0.0f) values.push_back(z);
  }
  if (values.empty()) return std::nullopt;
  auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
  std::nth_element(values.begin(), mid, values.end());
  return *mid;
}

}  // namespace

std::optional<DepthUnitMistake> GuessDepthUnitMistake(const cv::Mat& depth_m, const DepthRange& range) {
  const std::optional<double> median = MedianDepth(depth_m);
  if (!median || (*median >= range.z_min && *median <= range.z_max)) return std::nullopt;
  auto at_a_table = [&](double z) { return z >= std::max(0.2, range.z_min) && z <= std::min(3.0, range.z_max); };
  if (*median > std::max(kMaxPlausibleMedianDepth, range.z_max) && at_a_table(*median * 0.001)) {
    return DepthUnitMistake{*median, 0.001, "millimetres"};
  }
  struct Candidate {
    double factor;
    const char* unit;
  };
  const Candidate candidates[] = {{0.0001, "0.1 mm units"}, {0.01, "centimetres"}, {0.1, "0.1 mm units read as millimetres"},
                                  {0.001, "millimetres"}, {1000.0, "metres read as millimetres"}};
  for (const Candidate& c : candidates) {
    if (at_a_table(*median * c.factor)) return DepthUnitMistake{*median, c.factor, c.unit};
  }
  return std::nullopt;
}

std::string DepthUnitHint(const DepthUnitMistake& mistake, const std::string& millimetre_fix) {
  if (mistake.unit == "millimetres" && mistake.factor == 0.001 && mistake.median > kMaxPlausibleMedianDepth) {
    return MillimetreHint(mistake.median, millimetre_fix);
  }
  std::ostringstream s;
  s << "depth looks like " << mistake.unit << " (median " << std::fixed << std::setprecision(mistake.median < 0.1 ? 4 : 1)
    << mistake.median << " 'm', outside the valid range): multiply the depth scale (metres per depth unit) by "
    << std::defaultfloat << mistake.factor << ", which puts the median at " << std::setprecision(3)
    << mistake.median * mistake.factor << " m";
  return s.str();
}

std::string MillimetreHint(double median, const std::string& fix) {
  std::ostringstream s;
  s << "depth looks like millimetres (median " << std::fixed << std::setprecision(1) << median
    << " 'm'): " << fix;
  return s.str();
}

cv::Mat ParseNpyDepth(const std::string& bytes, const std::string& name,
                      const DepthReadOptions& options) {
  ThrowIfInvalid(options, "depth read options");
  static const char kMagic[] = "\x93NUMPY";
  GADS_THROW_UNLESS(bytes.size() >= 6 && std::memcmp(bytes.data(), kMagic, 6) == 0,
                    name << ": not a NumPy .npy file (bad magic string; expected "
                            "\\x93NUMPY)");
  GADS_THROW_UNLESS(bytes.size() >= 10, name << ": truncated .npy header (file has only "
                                              << bytes.size() << " bytes)");
  const auto* u = reinterpret_cast<const unsigned char*>(bytes.data());
  const int major = u[6], minor = u[7];
  GADS_THROW_UNLESS(major >= 1 && major <= 3,
                    name << ": unsupported .npy format version " << major << "." << minor
                         << "; expected 1.0, 2.0 or 3.0");
  std::size_t header_start = 10;
  std::uint64_t header_len = LoadLE(u + 8, 2);
  if (major >= 2) {
    GADS_THROW_UNLESS(bytes.size() >= 12, name << ": truncated .npy header (file has only "
                                                << bytes.size() << " bytes)");
    header_start = 12;
    header_len = LoadLE(u + 8, 4);
  }
  GADS_THROW_UNLESS(header_len <= bytes.size() - header_start,
                    name << ": truncated .npy header (header length " << header_len
                         << " exceeds the " << bytes.size() - header_start
                         << " bytes left in the file)");
  const std::string header_text = bytes.substr(header_start, header_len);
  const NpyHeader h = NpyHeaderParser(header_text, name).Parse();

  // dtype.
  const std::string& d = h.descr;
  GADS_THROW_UNLESS(!(d.size() >= 2 && d[0] == '>'),
                    name << ": dtype '" << d << "' is big-endian; expected little-endian "
                            "float32, float64 or uint16 ('<f4', '<f8' or '<u2')");
  int item_size = 0;
  char kind = 0;
  if (d == "<f4") {
    item_size = 4, kind = 'f';
  } else if (d == "<f8") {
    item_size = 8, kind = 'f';
  } else if (d == "<u2") {
    item_size = 2, kind = 'u';
  } else {
    GADS_THROW(name << ": dtype '" << d << "' is not supported; expected little-endian "
                       "float32, float64 or uint16 ('<f4', '<f8' or '<u2')");
  }

  // fortran_order.
  GADS_THROW_UNLESS(!h.fortran_order,
                    name << ": fortran_order is True; expected C order (fortran_order False)");

  // shape: (H, W), (H, W, 1) or (1, H, W).
  std::vector<std::uint64_t> shape = h.shape;
  const bool hw1 = shape.size() == 3 && shape[2] == 1;
  const bool one_hw = shape.size() == 3 && shape[0] == 1 && !hw1;
  GADS_THROW_UNLESS(shape.size() == 2 || hw1 || one_hw,
                    name << ": expected a 2-D depth array (H, W), (H, W, 1) or (1, H, W), got "
                            "shape "
                         << ShapeString(shape));
  if (hw1) shape.pop_back();
  if (one_hw) shape.erase(shape.begin());
  const std::uint64_t kMaxSide = 1u << 16;
  GADS_THROW_UNLESS(shape[0] > 0 && shape[1] > 0,
                    name << ": shape " << ShapeString(h.shape) << " is empty; expected H, W > 0");
  GADS_THROW_UNLESS(shape[0] <= kMaxSide && shape[1] <= kMaxSide,
                    name << ": shape " << ShapeString(h.shape) << " is too large; expected H, W <= "
                         << kMaxSide);
  const int rows = static_cast<int>(shape[0]);
  const int cols = static_cast<int>(shape[1]);

  // data.
  const std::size_t data_start = header_start + static_cast<std::size_t>(header_len);
  const std::uint64_t needed =
      static_cast<std::uint64_t>(rows) * static_cast<std::uint64_t>(cols) * item_size;
  const std::uint64_t have = bytes.size() - data_start;
  GADS_THROW_UNLESS(have >= needed, name << ": data is truncated: " << have
                                         << " bytes for shape " << ShapeString(h.shape)
                                         << " of dtype '" << d << "', expected " << needed);
  GADS_THROW_UNLESS(have == needed, name << ": " << have - needed
                                         << " unexpected bytes after the data of shape "
                                         << ShapeString(h.shape) << " of dtype '" << d
                                         << "' (expected " << needed << " data bytes)");

  cv::Mat depth(rows, cols, CV_32FC1);
  const unsigned char* p = u + data_start;
  for (int r = 0; r < rows; ++r) {
    float* out = depth.ptr<float>(r);
    for (int c = 0; c < cols; ++c, p += item_size) {
      if (kind == 'u') {
        out[c] = static_cast<float>(static_cast<double>(LoadLE(p, 2)) *
                                    options.npy_uint16_scale);
      } else if (item_size == 4) {
        const auto bits = static_cast<std::uint32_t>(LoadLE(p, 4));
        float v;
        std::memcpy(&v, &bits, 4);
        out[c] = static_cast<float>(static_cast<double>(v) * options.float_scale);
      } else {
        const std::uint64_t bits = LoadLE(p, 8);
        double v;
        std::memcpy(&v, &bits, 8);
        // Values beyond float range become +-inf and are then missing.
        out[c] = static_cast<float>(v * options.float_scale);
      }
    }
  }
  CheckDepthUnits(depth, options, name);
  SanitizeDepth(options.range, &depth);
  return depth;
}

cv::Mat ReadDepthMap(const std::string& path, const DepthReadOptions& options) {
  ThrowIfInvalid(options, "depth read options");
  CheckReadableFile(path);
  const std::string ext = LowerExtension(path);
  if (ext == ".npy") return ParseNpyDepth(ReadWholeFile(path), path, options);
  cv::Mat depth;
  if (ext == ".png") {
    const cv::Mat raw = ImreadOrThrow(path);
    GADS_THROW_UNLESS(raw.type() == CV_16UC1,
                      path << ": expected a 16-bit single-channel PNG, got "
                           << DescribeMatType(raw));
    raw.convertTo(depth, CV_32FC1, options.png_scale);
  } else if (ext == ".tif" || ext == ".tiff" || ext == ".exr") {
    const cv::Mat raw = ImreadOrThrow(path);
    GADS_THROW_UNLESS(raw.type() == CV_32FC1,
                      path << ": expected a 32-bit float single-channel image (metres), got "
                           << DescribeMatType(raw));
    depth = options.float_scale == 1.0 ? raw : cv::Mat(raw * options.float_scale);
  } else {
    GADS_THROW(path << ": unknown depth file extension '" << ext
                    << "'; expected .png, .tif, .tiff, .exr or .npy");
  }
  CheckDepthUnits(depth, options, path);
  SanitizeDepth(options.range, &depth);
  return depth;
}

std::string NpyPreamble(const std::string& descr, const std::vector<int>& shape) {
  std::ostringstream dict;
  dict << "{'descr': '" << descr << "', 'fortran_order': False, 'shape': (";
  for (std::size_t i = 0; i < shape.size(); ++i) dict << (i ? ", " : "") << shape[i];
  dict << (shape.size() == 1 ? ",), }" : "), }");
  std::string header = dict.str();
  // Pad with spaces and a final newline so the data starts at a multiple of
  // 64 bytes (numpy's own alignment).
  const std::size_t unpadded = 10 + header.size() + 1;
  header.append((64 - unpadded % 64) % 64, ' ');
  header.push_back('\n');
  std::string bytes = "\x93NUMPY";
  bytes.push_back('\x01');
  bytes.push_back('\x00');
  bytes.push_back(static_cast<char>(header.size() & 0xff));
  bytes.push_back(static_cast<char>((header.size() >> 8) & 0xff));
  return bytes + header;
}

void WriteDepthMap(const std::string& path, const cv::Mat& depth_m) {
  GADS_THROW_UNLESS(!depth_m.empty() && depth_m.type() == CV_32FC1,
                    path << ": depth map to write must be a non-empty CV_32FC1 (metres)");
  const std::string ext = LowerExtension(path);
  if (ext == ".npy") {
    std::string bytes = NpyPreamble("<f4", {depth_m.rows, depth_m.cols});
    bytes.reserve(bytes.size() + depth_m.total() * 4);
    for (int r = 0; r < depth_m.rows; ++r) {
      const float* row = depth_m.ptr<float>(r);
      for (int c = 0; c < depth_m.cols; ++c) {
        std::uint32_t bits;
        std::memcpy(&bits, &row[c], 4);
        for (int b = 0; b < 4; ++b) bytes.push_back(static_cast<char>((bits >> (8 * b)) & 0xff));
      }
    }
    WriteTextFile(path, bytes);
    return;
  }
  cv::Mat image;
  if (ext == ".png") {
    image.create(depth_m.size(), CV_16UC1);
    for (int r = 0; r < depth_m.rows; ++r) {
      const float* in = depth_m.ptr<float>(r);
      auto* out = image.ptr<std::uint16_t>(r);
      for (int c = 0; c < depth_m.cols; ++c) {
        const double mm = std::round(static_cast<double>(in[c]) * 1000.0);
        // NaN and negative depths are missing (0); beyond 65.535 m clamps.
        out[c] = !(mm > 0) ? 0 : static_cast<std::uint16_t>(std::min(mm, 65535.0));
      }
    }
  } else if (ext == ".tif" || ext == ".tiff" || ext == ".exr") {
    image = depth_m;
  } else {
    GADS_THROW(path << ": unknown depth file extension '" << ext
                    << "'; expected .png, .tif, .tiff, .exr or .npy");
  }
  EnableOpenExrOnce();
  bool ok = false;
  try {
    ok = WriteImageFile(path, image);
  } catch (const cv::Exception& e) {
    GADS_THROW(path << ": cannot write image: " << OneLine(e));
  }
  GADS_THROW_UNLESS(ok, path << ": cannot write image");
}

// ------------------------------------------------------------- intrinsics --

CameraIntrinsics ReadIntrinsics(const std::string& path) {
  return ParseIntrinsics(ReadWholeFile(path), path);
}

CameraIntrinsics ParseIntrinsics(const std::string& text, const std::string& path) {
  const std::string ext = LowerExtension(path);
  const Json j = (ext == ".yaml" || ext == ".yml") ? ParseYamlObject(text, path)
                                                   : ParseJsonObject(text, path);
  CameraIntrinsics k;
  if (Member(j, "_fx") != nullptr || Member(j, "fx") != nullptr) {
    const std::string prefix = Member(j, "_fx") != nullptr ? "_" : "";
    auto key = [&](const char* name) { return prefix + name; };
    k.fx = NumberField(j, path, key("fx"));
    k.fy = NumberField(j, path, key("fy"));
    k.cx = NumberField(j, path, key("cx"));
    k.cy = NumberField(j, path, key("cy"));
    k.width = IntField(j, path, key("width"));
    k.height = IntField(j, path, key("height"));
  } else if (Member(j, "camera_matrix") != nullptr) {
    k = CameraInfoYamlIntrinsics(j, path);
  } else if (Member(j, "K") != nullptr || Member(j, "k") != nullptr) {
    k = KMatrixIntrinsics(j, path);
  } else {
    GADS_THROW(path << ": missing key 'fx' (or Berkeley '_fx', ROS camera_info 'camera_matrix', "
                       "or 'K'); expected intrinsics in one of the forms of docs/formats.md");
  }
  std::string error;
  GADS_THROW_UNLESS(k.IsValid(&error), path << ": invalid intrinsics: " << error);
  return k;
}

void WriteIntrinsics(const std::string& path, const CameraIntrinsics& k) {
  std::string error;
  GADS_THROW_UNLESS(k.IsValid(&error), path << ": intrinsics to write are invalid: " << error);
  std::ostringstream s;
  s << "{\n"
    << "  \"fx\": " << ExactNumber(k.fx) << ",\n"
    << "  \"fy\": " << ExactNumber(k.fy) << ",\n"
    << "  \"cx\": " << ExactNumber(k.cx) << ",\n"
    << "  \"cy\": " << ExactNumber(k.cy) << ",\n"
    << "  \"width\": " << k.width << ",\n"
    << "  \"height\": " << k.height << "\n"
    << "}\n";
  WriteTextFile(path, s.str());
}

// ------------------------------------------------------------------ poses --

Pose ReadPose(const std::string& path) { return ParsePose(ReadWholeFile(path), path); }

Pose ParsePose(const std::string& text, const std::string& path) {
  if (LowerExtension(path) == ".tf") return ParseBerkeleyTf(text, path);
  return ParseJsonPose(text, path);
}

void WritePose(const std::string& path, const Pose& X_WC) {
  GADS_THROW_UNLESS(IsRigid(X_WC, kRigidTolerance),
                    path << ": pose to write is not rigid");
  Eigen::Quaterniond q(X_WC.linear());
  q.normalize();
  const Eigen::Vector3d t = X_WC.translation();
  std::ostringstream s;
  s << "{\n"
    << "  \"position\": [" << ExactNumber(t.x()) << ", " << ExactNumber(t.y()) << ", "
    << ExactNumber(t.z()) << "],\n"
    << "  \"quaternion_wxyz\": [" << ExactNumber(q.w()) << ", " << ExactNumber(q.x()) << ", "
    << ExactNumber(q.y()) << ", " << ExactNumber(q.z()) << "]\n"
    << "}\n";
  WriteTextFile(path, s.str());
}

std::string CheckCameraPoseAgainstTable(const Pose& X_WC, const Pose& X_CT,
                                        const std::string& pose_path) {
  const Eigen::Vector3d n_W = X_WC.linear() * X_CT.linear().col(2);
  if (n_W.z() >= 0.0) return "";
  std::optional<Eigen::Vector4d> numbers;  // the file's [w, x, y, z] as written
  if (LowerExtension(pose_path) != ".tf") {
    const std::string text = ReadWholeFile(pose_path);
    const Json j = ParseJsonObject(text, pose_path);
    if (const Json* q = Member(j, "quaternion_wxyz")) {
      const std::vector<double> v = NumberList(q, pose_path, "quaternion_wxyz", 4);
      numbers = Eigen::Vector4d(v[0], v[1], v[2], v[3]);
    }
  }
  return CheckCameraPoseAgainstTable(X_WC, X_CT, numbers, pose_path, "quaternion_wxyz");
}

namespace {

// [±1, 0, 0, 0]: the identity rotation.
bool IsIdentityQuaternion(const Eigen::Vector4d& wxyz) {
  return std::abs(std::abs(wxyz[0]) - wxyz.norm()) < 1e-9;
}

}  // namespace

std::string CheckCameraPoseAgainstTable(const Pose& X_WC, const Pose& X_CT,
                                        const std::optional<Eigen::Vector4d>& written_wxyz,
                                        const std::string& source, const std::string& key) {
  const Eigen::Vector3d n_C = X_CT.linear().col(2);  // z_T in C: toward the camera
  const Eigen::Vector3d n_W = X_WC.linear() * n_C;
  if (n_W.z() >= 0.0) return "";
  auto shown = [](double v) { return std::abs(v) < 0.005 ? 0.0 : v; };  // no "-0.00"
  std::ostringstream normal;
  normal << std::fixed << std::setprecision(2) << "(" << shown(n_W.x()) << ", "
         << shown(n_W.y()) << ", " << shown(n_W.z()) << ")";
  if (written_wxyz && written_wxyz->allFinite() && written_wxyz->norm() > 0) {
    const Eigen::Vector4d& v = *written_wxyz;
    // The same numbers as x, y, z, w.
    const Eigen::Quaterniond q_xyzw(v[3], v[0], v[1], v[2]);
    const Eigen::Vector3d n_W_xyzw = q_xyzw.normalized().toRotationMatrix() * n_C;
    GADS_THROW_UNLESS(n_W_xyzw.z() < std::cos(M_PI / 3),
                      source << ": the table faces down in the world frame (normal " << normal.str()
                             << " in W, which has z up), and reading key '" << key
                             << "' as [x, y, z, w] would make it face up: " << key
                             << " looks like x,y,z,w (ROS order): write [w, x, y, z] = [" << v[3]
                             << ", " << v[0] << ", " << v[1] << ", " << v[2] << "]"
                             << (IsIdentityQuaternion(v)
                                     ? "; or, if the identity was meant (W = the camera frame): W "
                                       "must have z up (docs/frames.md), so give no pose for "
                                       "grasps in the camera frame"
                                     : ""));
  }
  return source + ": warning: the table faces down in the world frame (normal " + normal.str() +
         " in W): the camera is below the table; W should have z up and the pose should be X_WC "
         "(the camera in the world, not X_CW) (docs/frames.md)";
}

// ------------------------------------------------------------ depth image --

DepthImage ReadDepthImage(const std::string& depth_path, const std::string& intrinsics_path,
                          const DepthReadOptions& options) {
  DepthImage image;
  image.intrinsics = ReadIntrinsics(intrinsics_path);
  image.depth = ReadDepthMap(depth_path, options);
  CheckDepthMatchesIntrinsics(image.depth, image.intrinsics,
                              depth_path + " (intrinsics " + intrinsics_path + ")");
  return image;
}

}  // namespace gads
