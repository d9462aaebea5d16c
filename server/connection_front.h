// The connections in front of the HTTP layer. cpp-httplib gives every connection a thread for
// its whole life, so idle, half-sent and slow clients would hold every thread and starve the
// probes. Here one poller thread holds each connection while it is idle or its request head is
// still arriving (a socket and a buffer of at most HeadLimits::max_head_bytes, no thread), with
// a deadline for the whole head and limits on connections in all and per client address; only a
// connection with a whole, well-formed head goes to a worker thread, which serves that request
// (and any already pipelined behind it) and gives the connection back. Heads that break a rule
// are answered here (RFC 9457 problem, Connection: close) without reaching a worker.
#pragma once

#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "http_framing.h"

namespace mds {

struct FrontOptions {
  int threads = 64;                                 // workers serving requests
  std::size_t max_connections = 512;                // open at once; 503 and close past it
  std::size_t max_connections_per_client = 64;      // per remote address (0 = no limit)
  std::chrono::milliseconds header_timeout{10000};  // for a whole request head, from its first byte
  std::chrono::milliseconds idle_timeout{5000};     // keep-alive wait for the next request
  HeadLimits limits;
};

// One client connection, owned by the front; a worker sees it while it serves a request.
struct Connection {
  int fd = -1;
  std::string remote_ip, local_ip;
  int remote_port = 0, local_port = 0;
  std::string buffer;        // bytes received and not yet consumed (the head being served first)
  RequestHead head;          // of the request a worker serves
  std::size_t requests = 0;  // served on this connection so far

  // The poller's: when it gives up waiting, and whether the connection is only being drained
  // before it closes (a lingering close lets a client still sending read the answer).
  std::chrono::steady_clock::time_point deadline;
  bool lingering = false;
  std::size_t lingered_bytes = 0;
};

enum class AfterRequest {
  kKeepAlive,    // framing intact: wait for (or serve) the next request
  kLingerClose,  // the answer is out but the body was not read to its end: drain briefly, close
  kClose,        // the connection is broken (timeout, bad chunk, client gone): close now
};

// A request the front answered itself, for the log and the metrics.
struct FrontRefusal {
  std::string remote_ip;
  int status = 0;
  std::string detail;
};

class ConnectionFront {
 public:
  using Serve = std::function<AfterRequest(Connection&)>;  // runs on a worker thread
  using OnRefusal = std::function<void(const FrontRefusal&)>;

  ConnectionFront(FrontOptions options, Serve serve, OnRefusal on_refusal);
  ~ConnectionFront();

  void start();
  void adopt(int fd);  // a socket just accepted; never blocks
  // Closes the waiting connections at once; requests being served get until `deadline`, then
  // their sockets are shut down (a stalled write ends); returns when every thread has ended.
  void stop(std::chrono::steady_clock::time_point deadline);
  bool stopping() const { return stopping_; }
  std::size_t open_connections() const;

 private:
  using Clock = std::chrono::steady_clock;
  void poll_loop();
  void worker_loop();
  void take_incoming();
  void on_readable(Connection& c);
  void expire(Clock::time_point now);
  void refuse(Connection& c, int status, const std::string& detail);  // answer, then linger
  void close_connection(std::unique_ptr<Connection> c);
  std::unique_ptr<Connection> take_waiting(int fd);  // out of the poller's set
  void hand_to_worker(std::unique_ptr<Connection> c);
  void give_back(std::unique_ptr<Connection> c);  // from a worker to the poller
  void serve_until_idle(std::unique_ptr<Connection> c);
  void wake_poller() const;

  FrontOptions options_;
  Serve serve_;
  OnRefusal on_refusal_;
  int epoll_fd_ = -1, wake_fd_ = -1;
  std::atomic<bool> stopping_{false};

  // The poller's own: connections waiting for bytes, by fd.
  std::map<int, std::unique_ptr<Connection>> waiting_;

  mutable std::mutex mutex_;
  std::condition_variable ready_cv_, idle_cv_;
  std::vector<std::unique_ptr<Connection>> incoming_;  // adopted or given back, for the poller
  std::deque<std::unique_ptr<Connection>> ready_;      // whole head received, for a worker
  std::set<Connection*> serving_;                      // on a worker now
  std::map<std::string, std::size_t> per_client_;
  std::size_t open_ = 0;

  std::thread poller_;
  std::vector<std::thread> workers_;
};

}  // namespace mds
