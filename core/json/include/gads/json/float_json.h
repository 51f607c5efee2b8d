// SPDX-License-Identifier: BSD-3-Clause
#pragma once
/// @file
/// How GADS prints floating-point numbers in JSON (the plan JSON of
/// docs/plan-json.md, `gads status --json`, the simulator's attempts.json
/// and results.json): a number that is exactly a float (a single-precision
/// value widened to double: qualities, pixels, depths from the float views,
/// float32 LCM fields) is written as the float's shortest form (0.085, not
/// 0.08500000089406967); any other number as the shortest text that reads
/// back as the same double (nlohmann-json's own printing). Header of
/// gads::json: nlohmann-json only, no LCM or MuJoCo, so the client and the
/// simulator share it.

#include <nlohmann/json.hpp>

namespace gads {

/// The JSON value of `x`: when `x` is exactly a float (a widened
/// single-precision value), the double nearest to the float's shortest
/// decimal form (so it prints as e.g. 0.085 and reads back as the same
/// float); otherwise `x` unchanged (printed shortest-round-trip as a double).
/// NaN and infinities are left as they are (the caller maps them to null).
/// Idempotent: ShortestFloatValue(ShortestFloatValue(x)) ==
/// ShortestFloatValue(x), so a value read back from such JSON and written
/// again prints the same.
double ShortestFloatValue(double x);

/// Applies ShortestFloatValue to every floating-point number in `json`,
/// recursively (integers, strings and the structure are untouched).
void ShortenFloats(nlohmann::ordered_json* json);

/// ShortenFloats for a plain (key-sorted) nlohmann::json.
void ShortenFloats(nlohmann::json* json);

}  // namespace gads
