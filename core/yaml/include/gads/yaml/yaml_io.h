#pragma once
/// @file
/// YAML files onto config structs (in the spirit of Drake's yaml_io): every
/// config struct gets a `Serialize(Archive*, T*)` overload listing its
/// fields with Visit(); the same list drives reading (unknown keys and
/// type errors are InputErrors naming the full key path) and writing.

#include <cstdint>
#include <optional>
#include <set>
#include <string>
#include <type_traits>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "gads/core/check.h"

namespace gads::yaml {

/// Reads fields from a YAML mapping; keys not visited are reported by
/// Finish(). `path` prefixes error messages ("planner.cem.p").
class Reader {
 public:
  /// `node` must be a mapping (or null: nothing to read).
  Reader(const YAML::Node& node, std::string path);

  /// Reads `key` into `value` when present; nested structs recurse through
  /// their Serialize overload.
  template <typename T>
  void Visit(const char* key, T* value);

  /// Throws InputError naming the first key that no Visit() consumed.
  void Finish() const;

 private:
  template <typename T>
  void ReadValue(const YAML::Node& node, const std::string& path, T* value);

  YAML::Node node_;
  std::string path_;
  std::set<std::string> visited_;
};

/// Writes fields into a YAML mapping.
class Writer {
 public:
  /// Writes `value` under `key`.
  template <typename T>
  void Visit(const char* key, T* value);
  /// The mapping written so far.
  const YAML::Node& node() const { return node_; }

 private:
  template <typename T>
  static YAML::Node ToNode(T* value);
  YAML::Node node_{YAML::NodeType::Map};
};

/// Reads a struct from `node` (unknown keys are errors).
template <typename T>
void LoadFromNode(const YAML::Node& node, const std::string& path, T* value) {
  Reader reader(node, path);
  Serialize(&reader, value);
  reader.Finish();
}

/// Writes a struct to a YAML mapping.
template <typename T>
YAML::Node SaveToNode(const T& value) {
  Writer writer;
  T copy = value;
  Serialize(&writer, &copy);
  return writer.node();
}

/// Parses a YAML file; throws InputError naming the file on syntax errors.
YAML::Node LoadFile(const std::string& path);

/// The shortest text that reads back as exactly `value` (std::to_chars:
/// 0.1 -> "0.1", not "0.10000000000000001"); ".inf", "-.inf", ".nan" for
/// the non-finite values (YAML 1.2 core schema).
std::string FormatNumber(double value);
/// The same for a float (shortest text that reads back as this float).
std::string FormatNumber(float value);

/// Emits a node as block-style YAML text.
std::string Dump(const YAML::Node& node);

// ---------------------------------------------------------------- details --

template <typename T>
struct IsOptional : std::false_type {};
template <typename T>
struct IsOptional<std::optional<T>> : std::true_type {};
template <typename T>
struct IsVector : std::false_type {};
template <typename T>
struct IsVector<std::vector<T>> : std::true_type {};

/// Scalars that map to YAML scalars directly.
template <typename T>
inline constexpr bool kIsScalar =
    std::is_arithmetic_v<T> || std::is_same_v<T, std::string>;

/// Enums with string names provide these two overloads (found by ADL):
///   std::string EnumToYaml(E);  E EnumFromYaml(const std::string&, E*);
template <typename T>
void Reader::ReadValue(const YAML::Node& node, const std::string& path, T* value) {
  if constexpr (std::is_same_v<T, bool>) {
    try {
      *value = node.as<bool>();
    } catch (const YAML::Exception&) {
      GADS_THROW(path << ": expected true or false, got '" << node.Scalar() << "'");
    }
  } else if constexpr (kIsScalar<T>) {
    GADS_THROW_UNLESS(node.IsScalar(), path << ": expected a scalar value");
    try {
      *value = node.as<T>();
    } catch (const YAML::Exception&) {
      GADS_THROW(path << ": expected "
                      << (std::is_integral_v<T> ? (std::is_unsigned_v<T> ? "a non-negative integer" : "an integer")
                          : std::is_floating_point_v<T> ? "a number" : "a string")
                      << ", got '" << node.Scalar() << "'");
    }
  } else if constexpr (std::is_enum_v<T>) {
    GADS_THROW_UNLESS(node.IsScalar(), path << ": expected a name");
    *value = EnumFromYaml(node.Scalar(), value, path);
  } else if constexpr (IsOptional<T>::value) {
    if (node.IsNull()) {
      value->reset();
    } else {
      typename T::value_type inner{};
      ReadValue(node, path, &inner);
      *value = inner;
    }
  } else if constexpr (IsVector<T>::value) {
    GADS_THROW_UNLESS(node.IsSequence(), path << ": expected a list");
    value->clear();
    for (size_t i = 0; i < node.size(); ++i) {
      typename T::value_type item{};
      ReadValue(node[i], path + "[" + std::to_string(i) + "]", &item);
      value->push_back(item);
    }
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    GADS_THROW_UNLESS(node.IsSequence() && node.size() == static_cast<size_t>(T::SizeAtCompileTime),
                      path << ": expected a list of " << T::SizeAtCompileTime << " numbers");
    for (int i = 0; i < T::SizeAtCompileTime; ++i) {
      double x = 0;
      ReadValue(node[i], path + "[" + std::to_string(i) + "]", &x);
      (*value)(i) = x;
    }
  } else {
    GADS_THROW_UNLESS(node.IsMap() || node.IsNull(), path << ": expected a mapping");
    LoadFromNode(node, path, value);
  }
}

template <typename T>
void Reader::Visit(const char* key, T* value) {
  visited_.insert(key);
  if (!node_.IsMap()) return;
  const YAML::Node child = node_[key];
  if (!child) return;
  ReadValue(child, path_.empty() ? std::string(key) : path_ + "." + key, value);
}

template <typename T>
YAML::Node Writer::ToNode(T* value) {
  if constexpr (std::is_floating_point_v<T>) {
    return YAML::Node(FormatNumber(*value));
  } else if constexpr (kIsScalar<T>) {
    return YAML::Node(*value);
  } else if constexpr (std::is_enum_v<T>) {
    return YAML::Node(EnumToYaml(*value));
  } else if constexpr (IsOptional<T>::value) {
    if (!value->has_value()) return YAML::Node(YAML::NodeType::Null);
    typename T::value_type inner = **value;
    return ToNode(&inner);
  } else if constexpr (IsVector<T>::value) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (auto& item : *value) seq.push_back(ToNode(&item));
    return seq;
  } else if constexpr (std::is_base_of_v<Eigen::MatrixBase<T>, T>) {
    YAML::Node seq(YAML::NodeType::Sequence);
    seq.SetStyle(YAML::EmitterStyle::Flow);
    for (int i = 0; i < T::SizeAtCompileTime; ++i)
      seq.push_back(FormatNumber(static_cast<double>((*value)(i))));
    return seq;
  } else {
    return SaveToNode(*value);
  }
}

template <typename T>
void Writer::Visit(const char* key, T* value) {
  node_[key] = ToNode(value);
}

}  // namespace gads::yaml
