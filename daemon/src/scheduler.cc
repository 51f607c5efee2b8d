#include "scheduler.h"

#include <sstream>
#include <string>
#include <vector>

#include "gads/core/check.h"

namespace gads::gadsd {

Scheduler::Scheduler(int max_robots, Publisher* publisher)
    : max_robots_(max_robots), publisher_(publisher), mailbox_(max_robots) {
  GADS_INVARIANT(publisher_ != nullptr, "Scheduler: publisher must not be null");
}

void Scheduler::Submit(const JobPtr& job) {
  std::optional<JobPtr> other;
  switch (mailbox_.Put(job->key, job, &other)) {
    case LatestMailbox<JobPtr>::PutResult::kQueued:
      break;
    case LatestMailbox<JobPtr>::PutResult::kSuperseded:
      publisher_->AnswerStatus(**other, plan_t::STATUS_DROPPED,
                               "superseded by request " + std::to_string(job->frame.request_id) +
                                   " of the same robot before planning started",
                               Outcome::kDropped);
      break;
    case LatestMailbox<JobPtr>::PutResult::kFull:
      publisher_->AnswerStatus(*job, plan_t::STATUS_DROPPED,
                               "daemon.max_robots = " + std::to_string(max_robots_) +
                                   " other robots have frames waiting",
                               Outcome::kTooManyRobots);
      break;
    case LatestMailbox<JobPtr>::PutResult::kClosed:
      publisher_->AnswerStatus(*job, plan_t::STATUS_SHUTTING_DOWN, "daemon shutting down",
                               Outcome::kAborted);
      break;
  }
}

std::optional<JobPtr> Scheduler::Take() {
  // Marked in flight under the mailbox's lock: Shutdown() never misses a
  // frame between the mailbox and the planner.
  return mailbox_.Take([&](JobPtr& job) {
    std::lock_guard<std::mutex> lock(flight_mutex_);
    in_flight_.insert(job);
  });
}

void Scheduler::Finish(const JobPtr& job) {
  {
    std::lock_guard<std::mutex> lock(flight_mutex_);
    in_flight_.erase(job);
  }
  flight_cv_.notify_all();
}

int Scheduler::Shutdown(Clock::time_point deadline, double grace_s) {
  for (auto& job : mailbox_.CloseAndDrain()) {
    publisher_->AnswerStatus(*job, plan_t::STATUS_SHUTTING_DOWN,
                             "daemon shutting down: the frame was not planned", Outcome::kAborted);
  }
  std::vector<JobPtr> abandoned;
  {
    std::unique_lock<std::mutex> lock(flight_mutex_);
    flight_cv_.wait_until(lock, deadline, [&] { return in_flight_.empty(); });
    abandoned.assign(in_flight_.begin(), in_flight_.end());
  }
  for (auto& job : abandoned) {
    std::ostringstream message;
    message << "daemon shutting down: plan abandoned after daemon.shutdown_grace = " << grace_s
            << " s";
    publisher_->AnswerStatus(*job, plan_t::STATUS_SHUTTING_DOWN, message.str(), Outcome::kAborted);
  }
  return static_cast<int>(abandoned.size());
}

int Scheduler::in_flight() const {
  std::lock_guard<std::mutex> lock(flight_mutex_);
  return static_cast<int>(in_flight_.size());
}

}  // namespace gads::gadsd
