#pragma once
/// @file
/// Overview plans remembered for their second sight. Internal to
/// gads::daemon.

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

/// Sessions by key, least recently used evicted first once more than
/// `capacity` are stored. Thread-safe.
class SessionStore {
 public:
  /// `capacity` >= 1 (daemon.session_capacity).
  explicit SessionStore(int capacity) : capacity_(static_cast<std::size_t>(capacity)) {}

  /// The key of request `request_id` of the robot with mailbox key `mailbox_key`.
  static std::string Key(const std::string& mailbox_key, std::int64_t request_id) {
    return mailbox_key + '\x1f' + std::to_string(request_id);
  }

  /// Stores (or replaces) `key`'s session as the most recently used.
  void Put(const std::string& key, const Session& session);

  /// `key`'s session (now the most recently used), or nullopt.
  std::optional<Session> Get(const std::string& key);

 private:
  using Entry = std::pair<std::string, Session>;
  const std::size_t capacity_;
  std::mutex mutex_;
  std::list<Entry> lru_;  // most recently used first
  std::unordered_map<std::string, std::list<Entry>::iterator> index_;
};

}  // namespace gads::gadsd
