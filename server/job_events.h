// The event fan-out: a store announces that a job changed (or that the queue gained work), and
// readers (event streams, synchronous requests, idle workers) wait on a subscription to it. An
// interface, passed in: in one process announcements go straight to the subscribers
// (LocalJobEvents); across replicas they travel through the database (PgJobEvents).
#pragma once

#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>

namespace mds {

// The topic a store announces when a job is queued: idle workers subscribe to it.
inline const std::string kQueueTopic = "queue";

class JobSubscription {
 public:
  virtual ~JobSubscription() = default;
  // True as soon as the topic was announced (or wake_all() was called) since the subscription
  // was made or the last wait returned true; false after `timeout` otherwise.
  virtual bool wait(std::chrono::milliseconds timeout) = 0;
};

class JobEvents {
 public:
  virtual ~JobEvents() = default;
  // `topic` (a job id or kQueueTopic) changed.
  virtual void publish(const std::string& topic) = 0;
  // Subscribe before reading the state, so no announcement between the read and the wait is lost.
  virtual std::unique_ptr<JobSubscription> subscribe(const std::string& topic) = 0;
  // Every subscriber's wait returns now (shutdown, or announcements that may have been lost).
  virtual void wake_all() = 0;
};

// Subscribers by topic in one process; what both implementations deliver to.
class EventHub {
 public:
  void deliver(const std::string& topic);
  void wake_all();
  std::unique_ptr<JobSubscription> subscribe(const std::string& topic);

 private:
  class Subscription;
  std::mutex mutex_;
  std::condition_variable announced_;
  std::multimap<std::string, Subscription*> subscribers_;
};

class LocalJobEvents final : public JobEvents {
 public:
  void publish(const std::string& topic) override { hub_.deliver(topic); }
  std::unique_ptr<JobSubscription> subscribe(const std::string& topic) override {
    return hub_.subscribe(topic);
  }
  void wake_all() override { hub_.wake_all(); }

 private:
  EventHub hub_;
};

}  // namespace mds
