// The event fan-out of a cluster: stores announce changes with NOTIFY on one channel (in the
// transaction that makes them, so an announcement is never seen before its change), and each
// replica LISTENs on one connection of its own and hands the payloads (job ids, or the queue
// topic) to its local subscribers. After the connection was lost, every subscriber is woken once
// (what happened meanwhile was not heard) and the listener connects again by itself.
#pragma once

#include <atomic>
#include <string>
#include <thread>

#include "job_events.h"
#include "pg_pool.h"

namespace mds {

inline const char* const kNotifyChannel = "meshdenoise";

class PgJobEvents final : public JobEvents {
 public:
  PgJobEvents(std::string url, PgPool& pool);
  ~PgJobEvents() override;

  void publish(const std::string& topic) override;  // NOTIFY outside any other transaction
  std::unique_ptr<JobSubscription> subscribe(const std::string& topic) override {
    return hub_.subscribe(topic);
  }
  void wake_all() override { hub_.wake_all(); }

  bool listening() const { return listening_; }

 private:
  void listen_loop();

  std::string url_;
  PgPool& pool_;
  EventHub hub_;
  std::atomic<bool> stopping_{false};
  std::atomic<bool> listening_{false};
  std::thread listener_;
};

}  // namespace mds
