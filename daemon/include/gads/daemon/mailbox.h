#pragma once
/// @file
/// A per-key latest-item mailbox (in the spirit of Drake's
/// LcmSubscriberSystem, which keeps only the newest message): each key
/// (robot) holds at most one pending item; putting a newer one supersedes
/// the old, which is handed back to the caller so that it can be answered.
/// Memory is bounded by max_keys pending items. Consumers take items round
/// robin over keys, in the order the keys became pending. Thread-safe.

#include <condition_variable>
#include <cstddef>
#include <deque>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace gads {

/// Latest-item mailbox of items of type T (movable), keyed by string.
template <typename T>
class LatestMailbox {
 public:
  /// Outcome of Put().
  enum class PutResult {
    kQueued,      ///< the key had nothing pending
    kSuperseded,  ///< the key's previous item was replaced (see `superseded`)
    kFull,        ///< max_keys other keys are pending: the item was not taken
    kClosed,      ///< Close() was called: the item was not taken
  };

  /// `max_keys` >= 1: most keys with a pending item at once.
  explicit LatestMailbox(int max_keys) : max_keys_(max_keys < 1 ? 1 : max_keys) {}

  /// Stores `item` as `key`'s pending item. On kSuperseded the replaced item
  /// is moved into `*superseded`; on kFull / kClosed `item` is moved back
  /// into `*superseded` (never nullptr).
  PutResult Put(const std::string& key, T item, std::optional<T>* superseded) {
    std::lock_guard<std::mutex> lock(mutex_);
    if (closed_) {
      *superseded = std::move(item);
      return PutResult::kClosed;
    }
    auto it = pending_.find(key);
    if (it != pending_.end()) {
      *superseded = std::move(it->second);
      it->second = std::move(item);
      return PutResult::kSuperseded;
    }
    if (static_cast<int>(pending_.size()) >= max_keys_) {
      *superseded = std::move(item);
      return PutResult::kFull;
    }
    pending_.emplace(key, std::move(item));
    order_.push_back(key);
    cv_.notify_one();
    return PutResult::kQueued;
  }

  /// Blocks until an item is pending (returns it, oldest pending key first)
  /// or the mailbox is closed (returns std::nullopt). `on_take`, when
  /// given, runs on the item under the mailbox's lock before Take()
  /// returns, so that CloseAndDrain() never misses an item in transit.
  template <typename OnTake>
  std::optional<T> Take(OnTake&& on_take) {
    std::unique_lock<std::mutex> lock(mutex_);
    cv_.wait(lock, [&] { return closed_ || !order_.empty(); });
    if (order_.empty()) return std::nullopt;
    const std::string key = std::move(order_.front());
    order_.pop_front();
    auto it = pending_.find(key);
    T item = std::move(it->second);
    pending_.erase(it);
    on_take(item);
    return item;
  }
  /// Take() without a callback.
  std::optional<T> Take() {
    return Take([](T&) {});
  }

  /// Closes the mailbox (Take() returns std::nullopt from now on, Put()
  /// kClosed) and returns every item still pending.
  std::vector<T> CloseAndDrain() {
    std::lock_guard<std::mutex> lock(mutex_);
    closed_ = true;
    std::vector<T> items;
    for (const auto& key : order_) items.push_back(std::move(pending_.at(key)));
    order_.clear();
    pending_.clear();
    cv_.notify_all();
    return items;
  }

  /// Number of keys with a pending item.
  int size() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return static_cast<int>(pending_.size());
  }

 private:
  const int max_keys_;
  mutable std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::string, T> pending_;
  std::deque<std::string> order_;
  bool closed_ = false;
};

}  // namespace gads
