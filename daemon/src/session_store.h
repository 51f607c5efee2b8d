#pragma once
/// @file
/// Overview plans remembered for their second sight. Internal to
/// gads::daemon.

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <list>
#include <mutex>
#include <optional>
#include <string>
#include <unordered_map>
#include <utility>

#include "job.h"

namespace gads::gadsd {

/// Sessions by key. A session lives `timeout` after it was stored or last
/// used (daemon.session_timeout); beyond `capacity` sessions the least
/// recently used one is evicted first (daemon.session_capacity). Sessions
/// forgotten before any second sight used them are counted: expired (the
/// robot never sent it, e.g. it died between its two frames) or evicted.
/// Thread-safe.
class SessionStore {
 public:
  /// `capacity` >= 1, `timeout` > 0.
  SessionStore(int capacity, Clock::duration timeout)
      : capacity_(static_cast<std::size_t>(capacity)), timeout_(timeout) {}

  /// The key of request `request_id` of the robot with mailbox key `mailbox_key`.
  static std::string Key(const std::string& mailbox_key, std::int64_t request_id) {
    return mailbox_key + '\x1f' + std::to_string(request_id);
  }

  /// Stores (or replaces) `key`'s session at `now` as the most recently used.
  void Put(const std::string& key, const Session& session, Clock::time_point now);

  /// `key`'s session (now the most recently used and marked used), or
  /// nullopt when it is unknown or expired at `now`.
  std::optional<Session> Get(const std::string& key, Clock::time_point now);

  /// Forgets the sessions expired at `now` (cheap when none is: the oldest
  /// is checked first).
  void Expire(Clock::time_point now);

  /// Sessions stored now.
  int size() const;
  /// Sessions forgotten unused because session_timeout passed.
  std::int64_t expired() const { return expired_.load(); }
  /// Sessions forgotten unused because session_capacity newer ones came.
  std::int64_t evicted() const { return evicted_.load(); }

 private:
  struct Entry {
    std::string key;
    Session session;
    Clock::time_point expires;
    bool used = false;  // a second sight got it
  };
  // The expiry of an entry stored or used at `now`; `mutex_` held.
  Clock::time_point NextExpiry(Clock::time_point now) const;
  // Drops the least recently used entry; `mutex_` held.
  void PopOldest(std::atomic<std::int64_t>* unused_counter);

  const std::size_t capacity_;
  const Clock::duration timeout_;
  mutable std::mutex mutex_;
  std::list<Entry> lru_;  // most recently used first, so expiry times descend
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
  std::atomic<std::int64_t> expired_{0}, evicted_{0};
};

}  // namespace gads::gadsd
