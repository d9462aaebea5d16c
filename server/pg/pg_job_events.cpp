#include "pg_job_events.h"

#include <pqxx/pqxx>

#include "log.h"

namespace mds {

namespace {

class Receiver final : public pqxx::notification_receiver {
 public:
  Receiver(pqxx::connection& c, EventHub& hub) : pqxx::notification_receiver(c, kNotifyChannel), hub_(hub) {}
  void operator()(const std::string& payload, int) override { hub_.deliver(payload); }

 private:
  EventHub& hub_;
};

}  // namespace

PgJobEvents::PgJobEvents(std::string url, PgPool& pool)
    : url_(with_connect_timeout(url)), pool_(pool), listener_([this] { listen_loop(); }) {}

PgJobEvents::~PgJobEvents() {
  stopping_ = true;
  listener_.join();
}

void PgJobEvents::publish(const std::string& topic) {
  pool_.run([&](pqxx::connection& c) {
    pqxx::nontransaction tx(c);
    tx.exec_params("SELECT pg_notify($1, $2)", kNotifyChannel, topic);
  });
}

void PgJobEvents::listen_loop() {
  auto retry = std::chrono::milliseconds(100);
  bool said_lost = false;
  while (!stopping_) {
    try {
      pqxx::connection connection(url_);
      Receiver receiver(connection, hub_);
      connection.get_notifs();  // issues the LISTEN
      listening_ = true;
      if (said_lost) log_info("listening to the database's job events again");
      said_lost = false;
      retry = std::chrono::milliseconds(100);
      hub_.wake_all();  // whatever was announced while not listening: look again
      while (!stopping_) connection.await_notification(0, 200'000);  // short, so a stop is seen
    } catch (const std::exception& e) {
      if (!said_lost)
        log_warn(std::string("job events from the database lost: ") + one_line(e.what()) + "; reconnecting");
      said_lost = true;
    }
    listening_ = false;
    hub_.wake_all();
    for (auto waited = std::chrono::milliseconds(0); waited < retry && !stopping_;
         waited += std::chrono::milliseconds(50))
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    retry = std::min(retry * 2, std::chrono::milliseconds(2000));
  }
}

}  // namespace mds
