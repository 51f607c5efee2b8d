// SPDX-License-Identifier: BSD-3-Clause
#include "gads/json/float_json.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <system_error>

namespace gads {
namespace {

template <typename Json>
void ShortenFloatsIn(Json* json) {
  if (json->is_number_float()) {
    *json = ShortestFloatValue(json->template get<double>());
  } else if (json->is_structured()) {
    for (auto& child : *json) ShortenFloatsIn(&child);
  }
}

}  // namespace

double ShortestFloatValue(double x) {
  if (!std::isfinite(x)) return x;
  const float f = static_cast<float>(x);
  if (static_cast<double>(f) != x) return x;  // a genuine double: printed as it is
  char text[64];
  const auto [end, ec] = std::to_chars(text, text + sizeof(text) - 1, f);
  if (ec != std::errc()) return x;
  *end = '\0';
  return std::strtod(text, nullptr);
}

void ShortenFloats(nlohmann::ordered_json* json) { ShortenFloatsIn(json); }

void ShortenFloats(nlohmann::json* json) { ShortenFloatsIn(json); }

}  // namespace gads
