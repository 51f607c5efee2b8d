// SPDX-License-Identifier: BSD-3-Clause
// Shortest float printing of the JSON GADS writes (gads/json/float_json.h).
#include "gads/json/float_json.h"

#include <string>

#include <gtest/gtest.h>

namespace gads {
namespace {

TEST(FloatJson, AWidenedFloatBecomesItsShortestFormAndADoubleStaysExact) {
  // A double that is not exactly a float is left exactly as it is.
  EXPECT_EQ(ShortestFloatValue(0.1), 0.1);
  EXPECT_EQ(ShortestFloatValue(1.4677618458938955), 1.4677618458938955);
  // A widened float: the double of its shortest decimal form.
  EXPECT_EQ(ShortestFloatValue(static_cast<float>(0.1)), 0.1);
  EXPECT_EQ(ShortestFloatValue(static_cast<float>(0.085)), 0.085);
  EXPECT_EQ(ShortestFloatValue(0.5), 0.5);
  EXPECT_EQ(ShortestFloatValue(3.0), 3.0);
  // Read back as a float, the shortened value is the same float.
  EXPECT_EQ(static_cast<float>(ShortestFloatValue(static_cast<float>(0.7467409))),
            static_cast<float>(0.7467409));
}

TEST(FloatJson, ShorteningTwiceGivesTheSameValue) {
  for (const double x : {static_cast<double>(0.085f), static_cast<double>(1e-7f), 0.1, 20.25,
                         static_cast<double>(123456.789f), 1.4677618458938955, -0.0}) {
    const double once = ShortestFloatValue(x);
    EXPECT_EQ(ShortestFloatValue(once), once) << x;
    // Printed and parsed back, it is the same double (what a reader sees).
    const nlohmann::json j = once;
    EXPECT_EQ(nlohmann::json::parse(j.dump()).get<double>(), once) << x;
  }
}

TEST(FloatJson, ShortenFloatsLeavesIntegersAndStringsAlone) {
  nlohmann::ordered_json j = {{"n", 7}, {"s", "x"}, {"a", {static_cast<double>(0.085f), 2}}};
  ShortenFloats(&j);
  EXPECT_EQ(j.dump(), R"({"n":7,"s":"x","a":[0.085,2]})");
  EXPECT_TRUE(j["n"].is_number_integer());
  // The plain (key-sorted) json too.
  nlohmann::json plain = {{"b", {{"c", static_cast<double>(0.3f)}}}, {"a", 0.3}};
  ShortenFloats(&plain);
  EXPECT_EQ(plain.dump(), R"({"a":0.3,"b":{"c":0.3}})");
}

}  // namespace
}  // namespace gads
