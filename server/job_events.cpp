#include "job_events.h"

namespace mds {

class EventHub::Subscription final : public JobSubscription {
 public:
  Subscription(EventHub& hub, std::multimap<std::string, Subscription*>::iterator place)
      : hub_(hub), place_(place) {}
  ~Subscription() override {
    std::lock_guard<std::mutex> lock(hub_.mutex_);
    hub_.subscribers_.erase(place_);
  }
  bool wait(std::chrono::milliseconds timeout) override {
    std::unique_lock<std::mutex> lock(hub_.mutex_);
    const bool announced = hub_.announced_.wait_for(lock, timeout, [&] { return pending_; });
    pending_ = false;
    return announced;
  }

  bool pending_ = false;  // under hub_.mutex_

 private:
  EventHub& hub_;
  std::multimap<std::string, Subscription*>::iterator place_;
};

void EventHub::deliver(const std::string& topic) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    const auto [first, last] = subscribers_.equal_range(topic);
    if (first == last) return;
    for (auto it = first; it != last; ++it) it->second->pending_ = true;
  }
  announced_.notify_all();
}

void EventHub::wake_all() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    for (auto& [topic, subscription] : subscribers_) subscription->pending_ = true;
  }
  announced_.notify_all();
}

std::unique_ptr<JobSubscription> EventHub::subscribe(const std::string& topic) {
  std::lock_guard<std::mutex> lock(mutex_);
  // The node is placed first and filled in below, so that the subscription knows its place.
  auto place = subscribers_.emplace(topic, nullptr);
  auto subscription = std::make_unique<Subscription>(*this, place);
  place->second = subscription.get();
  return subscription;
}

}  // namespace mds
