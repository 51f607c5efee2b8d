#include "session_store.h"

namespace gads::gadsd {

void SessionStore::PopOldest(std::atomic<std::int64_t>* unused_counter) {
  if (!lru_.back().used) ++*unused_counter;
  index_.erase(lru_.back().key);
  lru_.pop_back();
}

Clock::time_point SessionStore::NextExpiry(Clock::time_point now) const {
  // Never before the newest entry's: the list stays ordered by expiry even
  // when two threads' clock readings reach the lock out of order.
  const Clock::time_point t = now + timeout_;
  return lru_.empty() || lru_.front().expires <= t ? t : lru_.front().expires;
}

void SessionStore::Put(const std::string& key, const Session& session, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = index_.find(key);
  if (it != index_.end()) {
    lru_.erase(it->second);
    index_.erase(it);
  }
  lru_.push_front(Entry{key, session, NextExpiry(now), false});
  index_[key] = lru_.begin();
  while (lru_.size() > capacity_) PopOldest(&evicted_);
}

std::optional<Session> SessionStore::Get(const std::string& key, Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  auto it = index_.find(key);
  if (it == index_.end()) return std::nullopt;
  if (it->second->expires <= now) {
    // Everything older expired too: the list is ordered by expiry.
    while (!lru_.empty() && lru_.back().expires <= now) PopOldest(&expired_);
    return std::nullopt;
  }
  const Clock::time_point expires = NextExpiry(now);
  lru_.splice(lru_.begin(), lru_, it->second);
  Entry& e = lru_.front();
  e.used = true;
  e.expires = expires;
  return e.session;
}

void SessionStore::Expire(Clock::time_point now) {
  std::lock_guard<std::mutex> lock(mutex_);
  while (!lru_.empty() && lru_.back().expires <= now) PopOldest(&expired_);
}

int SessionStore::size() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return static_cast<int>(lru_.size());
}

}  // namespace gads::gadsd
