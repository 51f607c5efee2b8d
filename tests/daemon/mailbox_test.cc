// LatestMailbox: one pending item per key, superseded items handed back,
// bounded keys, round-robin order, close-and-drain.
#include <atomic>
#include <map>
#include <thread>

#include <gtest/gtest.h>

#include "gads/daemon/mailbox.h"

namespace gads {
namespace {

using Box = LatestMailbox<int>;

TEST(LatestMailbox, NewerItemSupersedesAndIsTakenOnce) {
  Box box(4);
  std::optional<int> old;
  EXPECT_EQ(box.Put("a", 1, &old), Box::PutResult::kQueued);
  EXPECT_FALSE(old);
  EXPECT_EQ(box.Put("a", 2, &old), Box::PutResult::kSuperseded);
  EXPECT_EQ(*old, 1);
  EXPECT_EQ(box.size(), 1);
  EXPECT_EQ(*box.Take(), 2);
  EXPECT_EQ(box.size(), 0);
}

TEST(LatestMailbox, KeysAreServedInTheOrderTheyBecamePending) {
  Box box(4);
  std::optional<int> old;
  box.Put("b", 1, &old);
  box.Put("a", 2, &old);
  box.Put("b", 3, &old);  // b keeps its place
  box.Put("c", 4, &old);
  EXPECT_EQ(*box.Take(), 3);
  EXPECT_EQ(*box.Take(), 2);
  EXPECT_EQ(*box.Take(), 4);
}

TEST(LatestMailbox, FullRejectsNewKeysButNotPendingOnes) {
  Box box(2);
  std::optional<int> old;
  box.Put("a", 1, &old);
  box.Put("b", 2, &old);
  EXPECT_EQ(box.Put("c", 3, &old), Box::PutResult::kFull);
  EXPECT_EQ(*old, 3);
  EXPECT_EQ(box.Put("a", 4, &old), Box::PutResult::kSuperseded);
  EXPECT_EQ(*old, 1);
  box.Take();
  EXPECT_EQ(box.Put("c", 5, &old), Box::PutResult::kQueued);
}

TEST(LatestMailbox, CloseDrainsAndWakesTakers) {
  Box box(4);
  std::optional<int> old;
  box.Put("a", 1, &old);
  box.Put("b", 2, &old);
  std::atomic<int> woke{0};
  std::thread waiter;
  {
    Box empty(1);
    waiter = std::thread([&] {
      if (!empty.Take()) ++woke;
    });
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
    EXPECT_TRUE(empty.CloseAndDrain().empty());
    waiter.join();
  }
  EXPECT_EQ(woke, 1);
  const std::vector<int> rest = box.CloseAndDrain();
  EXPECT_EQ(rest, (std::vector<int>{1, 2}));
  EXPECT_FALSE(box.Take());
  EXPECT_EQ(box.Put("a", 9, &old), Box::PutResult::kClosed);
  EXPECT_EQ(*old, 9);
}

TEST(LatestMailbox, TakeCallbackRunsBeforeDrainCanMissTheItem) {
  Box box(2);
  std::optional<int> old;
  box.Put("a", 7, &old);
  int seen = 0;
  EXPECT_EQ(*box.Take([&](int& v) { seen = v; }), 7);
  EXPECT_EQ(seen, 7);
}

TEST(LatestMailbox, ConcurrentProducersEveryItemTakenOrSupersededAndLastOneTaken) {
  const int kKeys = 3, kPerKey = 20000;
  Box box(kKeys);
  std::atomic<int> superseded{0};
  std::map<int, int> last_taken;  // key -> last value taken
  std::atomic<int> taken{0};
  std::thread consumer([&] {
    while (auto v = box.Take()) {
      last_taken[*v / kPerKey] = std::max(last_taken[*v / kPerKey], *v);
      ++taken;
    }
  });
  std::vector<std::thread> producers;
  for (int k = 0; k < kKeys; ++k) {
    producers.emplace_back([&, k] {
      std::optional<int> old;
      for (int i = 0; i < kPerKey; ++i) {
        if (box.Put("k" + std::to_string(k), k * kPerKey + i, &old) == Box::PutResult::kSuperseded) {
          ++superseded;
        }
      }
    });
  }
  for (auto& t : producers) t.join();
  while (box.size() > 0) std::this_thread::yield();
  box.CloseAndDrain();
  consumer.join();
  EXPECT_EQ(taken + superseded, kKeys * kPerKey);
  for (int k = 0; k < kKeys; ++k) EXPECT_EQ(last_taken[k], k * kPerKey + kPerKey - 1);
}

}  // namespace
}  // namespace gads
