// check.h: the two kinds of error and the macros that throw them.
#include "gads/core/check.h"

#include <string>

#include <gtest/gtest.h>

namespace gads {
namespace {

// The message of what `f` throws as E ("" when it throws nothing).
template <typename E, typename F>
std::string MessageOf(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  return "";
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

TEST(CheckTest, ThrowUnlessIsAnInputErrorWithUserTextAndTheLocationApart) {
  const int fx = -3;
  const int line = __LINE__ + 1;
  auto f = [&] { GADS_THROW_UNLESS(fx > 0, "fx = " << fx << " must be > 0"); };
  EXPECT_THROW(f(), InputError);
  try {
    f();
  } catch (const InputError& e) {
    // what(): the user's text only; the location is in where().
    EXPECT_EQ(std::string(e.what()), "fx = -3 must be > 0");
    const std::string where = "failed: fx > 0 at check_test.cc:" + std::to_string(line);
    EXPECT_EQ(e.where(), where);
    EXPECT_EQ(e.Describe(false), "fx = -3 must be > 0");
    EXPECT_EQ(e.Describe(true), "fx = -3 must be > 0 [" + where + "]");
  }
  EXPECT_NO_THROW(GADS_THROW_UNLESS(fx < 0, "never"));
}

TEST(CheckTest, RunWithExitCodesPrintsTheLocationOnlyWhenVerbose) {
  auto fail = [] {
    GADS_THROW_UNLESS(1 + 1 == 3, "depth.npy: bad shape");
    return 0;
  };
  for (const bool verbose : {false, true}) {
    ::testing::internal::CaptureStderr();
    EXPECT_EQ(RunWithExitCodes("prog", fail, verbose), kExitBadInput);
    const std::string err = ::testing::internal::GetCapturedStderr();
    EXPECT_TRUE(Contains(err, "prog: depth.npy: bad shape")) << err;
    EXPECT_EQ(Contains(err, "check_test.cc:"), verbose) << err;
    EXPECT_EQ(Contains(err, "[failed: 1 + 1 == 3 at "), verbose) << err;
  }
  // A GADS_THROW has no location: nothing is appended, verbose or not.
  ::testing::internal::CaptureStderr();
  RunWithExitCodes("prog", [] () -> int { GADS_THROW("plain"); }, true);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "prog: plain\n");
  // An InvariantError (a bug) keeps its location in the message.
  ::testing::internal::CaptureStderr();
  EXPECT_EQ(RunWithExitCodes("prog", [] () -> int { GADS_INVARIANT(false, "oops"); return 0; }),
            kExitInternalError);
  EXPECT_TRUE(Contains(::testing::internal::GetCapturedStderr(), "check_test.cc:"));
}

TEST(CheckTest, ThrowIsAnInputErrorWithTheStreamedMessage) {
  const std::string m = MessageOf<InputError>([] { GADS_THROW("file " << 7 << ": bad"); });
  EXPECT_EQ(m, "file 7: bad");
}

TEST(CheckTest, InvariantIsAnInvariantErrorNamingConditionAndLine) {
  const void* scratch = nullptr;
  const int line = __LINE__ + 1;
  auto f = [&] { GADS_INVARIANT(scratch != nullptr, "scratch must not be null (" << 42 << ")"); };
  EXPECT_THROW(f(), InvariantError);
  const std::string m = MessageOf<InvariantError>(f);
  EXPECT_TRUE(Contains(m, "scratch must not be null (42)")) << m;
  EXPECT_TRUE(Contains(m, "[invariant failed: scratch != nullptr at check_test.cc:" +
                              std::to_string(line) + "]"))
      << m;
  int x = 1;
  EXPECT_NO_THROW(GADS_INVARIANT(x == 1, "never"));
}

TEST(CheckTest, TheKindsAreDistinct) {
  // Code that reports bad input (catch InputError) does not swallow a bug.
  bool caught_as_input = false;
  try {
    try {
      GADS_INVARIANT(false, "a bug");
    } catch (const InputError&) {
      caught_as_input = true;
    }
  } catch (const InvariantError&) {
  }
  EXPECT_FALSE(caught_as_input);
  EXPECT_THROW(GADS_INVARIANT(false, ""), std::logic_error);
  EXPECT_THROW(GADS_THROW_UNLESS(false, ""), std::runtime_error);
  EXPECT_NE(kExitBadInput, kExitInternalError);
  EXPECT_EQ(kExitBadInput, 2);
  EXPECT_EQ(kExitInternalError, 3);
}

TEST(CheckTest, ConditionEvaluatedOnceAndDetailsOnlyOnFailure) {
  int evaluated = 0, described = 0;
  auto describe = [&] { return ++described; };
  GADS_INVARIANT(++evaluated == 1, "details " << describe());
  GADS_THROW_UNLESS(++evaluated == 2, "details " << describe());
  EXPECT_EQ(evaluated, 2);
  EXPECT_EQ(described, 0);
  EXPECT_THROW(GADS_INVARIANT(++evaluated == 0, "details " << describe()), InvariantError);
  EXPECT_EQ(evaluated, 3);
  EXPECT_EQ(described, 1);
}

}  // namespace
}  // namespace gads
