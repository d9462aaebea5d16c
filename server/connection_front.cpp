#include "connection_front.h"

#include "problem.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/epoll.h>
#include <sys/eventfd.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>

namespace mds {

namespace {

// What a lingering close reads and drops at most, and for how long, before it closes anyway.
constexpr std::size_t kLingerBytes = 1u << 20;
constexpr std::chrono::seconds kLingerTime{2};
// Ready requests waiting for a worker beyond which new ones are refused at once (503).
constexpr std::size_t kReadyPerThread = 4;

void address_of(int fd, bool peer, std::string& ip, int& port) {
  sockaddr_storage addr{};
  socklen_t len = sizeof addr;
  const int rc = peer ? getpeername(fd, reinterpret_cast<sockaddr*>(&addr), &len)
                      : getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len);
  if (rc != 0) return;
  char text[INET6_ADDRSTRLEN] = "";
  if (addr.ss_family == AF_INET) {
    const auto* in = reinterpret_cast<const sockaddr_in*>(&addr);
    inet_ntop(AF_INET, &in->sin_addr, text, sizeof text);
    port = ntohs(in->sin_port);
  } else if (addr.ss_family == AF_INET6) {
    const auto* in6 = reinterpret_cast<const sockaddr_in6*>(&addr);
    inet_ntop(AF_INET6, &in6->sin6_addr, text, sizeof text);
    port = ntohs(in6->sin6_port);
  }
  ip = text;
}

// The whole answer to a request the front refuses: small enough for one send on a fresh socket.
std::string refusal_bytes(int status, const std::string& detail) {
  const Problem problem = make_problem(status, detail);
  const std::string body = to_wire(problem.to_json());
  std::string head = "HTTP/1.1 " + std::to_string(status) + " " + problem.title + "\r\n";
  head += "Content-Type: application/problem+json\r\nContent-Length: " + std::to_string(body.size()) + "\r\n";
  if (status == 503) head += "Retry-After: 2\r\n";
  return head + "Connection: close\r\n\r\n" + body;
}

void send_best_effort(int fd, const std::string& bytes) {
  std::size_t sent = 0;
  while (sent < bytes.size()) {
    const ssize_t n = ::send(fd, bytes.data() + sent, bytes.size() - sent, MSG_NOSIGNAL | MSG_DONTWAIT);
    if (n <= 0) return;
    sent += static_cast<std::size_t>(n);
  }
}

// The answer is out: send FIN, then read and drop what the client still sends for a while,
// so that it reads the answer instead of a reset.
void start_linger(Connection& c) {
  ::shutdown(c.fd, SHUT_WR);
  c.lingering = true;
  c.buffer.clear();
  c.deadline = std::chrono::steady_clock::now() + kLingerTime;
}

}  // namespace

ConnectionFront::ConnectionFront(FrontOptions options, Serve serve, OnRefusal on_refusal)
    : options_(std::move(options)), serve_(std::move(serve)), on_refusal_(std::move(on_refusal)) {
  epoll_fd_ = epoll_create1(EPOLL_CLOEXEC);
  wake_fd_ = eventfd(0, EFD_NONBLOCK | EFD_CLOEXEC);
  epoll_event ev{};
  ev.events = EPOLLIN;
  ev.data.fd = wake_fd_;
  epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, wake_fd_, &ev);
}

ConnectionFront::~ConnectionFront() {
  stop(Clock::now());
  ::close(epoll_fd_);
  ::close(wake_fd_);
}

void ConnectionFront::start() {
  poller_ = std::thread([this] { poll_loop(); });
  for (int i = 0; i < std::max(1, options_.threads); ++i) workers_.emplace_back([this] { worker_loop(); });
}

std::size_t ConnectionFront::open_connections() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return open_;
}

void ConnectionFront::wake_poller() const {
  const uint64_t one = 1;
  [[maybe_unused]] const ssize_t n = ::write(wake_fd_, &one, sizeof one);
}

void ConnectionFront::adopt(int fd) {
  auto c = std::make_unique<Connection>();
  c->fd = fd;
  address_of(fd, true, c->remote_ip, c->remote_port);
  address_of(fd, false, c->local_ip, c->local_port);
  std::string refused;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    std::size_t& mine = per_client_[c->remote_ip];
    if (stopping_) {
      refused = "the server is shutting down; retry on another instance";
    } else if (open_ >= options_.max_connections) {
      refused = "the server has " + std::to_string(open_) + " connections open, its limit; retry shortly";
    } else if (options_.max_connections_per_client > 0 && mine >= options_.max_connections_per_client) {
      refused =
          "this address has " + std::to_string(mine) + " connections open, the limit per client; reuse one";
    } else {
      ++mine;
      ++open_;
    }
    if (mine == 0) per_client_.erase(c->remote_ip);
  }
  if (!refused.empty()) {
    send_best_effort(fd, refusal_bytes(503, refused));
    ::shutdown(fd, SHUT_RDWR);
    ::close(fd);
    on_refusal_({c->remote_ip, 503, refused});
    return;
  }
  const int one = 1;
  setsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &one, sizeof one);
  fcntl(fd, F_SETFL, fcntl(fd, F_GETFL) | O_NONBLOCK);
  c->deadline = Clock::now() + options_.header_timeout;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    incoming_.push_back(std::move(c));
  }
  wake_poller();
}

void ConnectionFront::close_connection(std::unique_ptr<Connection> c) {
  ::close(c->fd);
  std::lock_guard<std::mutex> lock(mutex_);
  --open_;
  auto it = per_client_.find(c->remote_ip);
  if (it != per_client_.end() && --it->second == 0) per_client_.erase(it);
}

void ConnectionFront::take_incoming() {
  std::vector<std::unique_ptr<Connection>> arrived;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    arrived.swap(incoming_);
  }
  for (auto& c : arrived) {
    epoll_event ev{};
    ev.events = EPOLLIN | EPOLLRDHUP;
    ev.data.fd = c->fd;
    epoll_ctl(epoll_fd_, EPOLL_CTL_ADD, c->fd, &ev);
    Connection& ref = *c;
    waiting_[c->fd] = std::move(c);
    if (!ref.buffer.empty() && !ref.lingering) on_readable(ref);  // a returned connection's partial head
  }
}

void ConnectionFront::refuse(Connection& c, int status, const std::string& detail) {
  send_best_effort(c.fd, refusal_bytes(status, detail));
  start_linger(c);
  on_refusal_({c.remote_ip, status, detail});
}

std::unique_ptr<Connection> ConnectionFront::take_waiting(int fd) {
  epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
  auto owned = std::move(waiting_[fd]);
  waiting_.erase(fd);
  return owned;
}

void ConnectionFront::hand_to_worker(std::unique_ptr<Connection> c) {
  std::unique_lock<std::mutex> lock(mutex_);
  if (ready_.size() >= kReadyPerThread * static_cast<std::size_t>(std::max(1, options_.threads))) {
    lock.unlock();
    Connection& ref = *c;
    refuse(ref, 503, "the server is busy; retry shortly");
    give_back(std::move(c));
    return;
  }
  ready_.push_back(std::move(c));
  ready_cv_.notify_one();
}

void ConnectionFront::on_readable(Connection& c) {
  char chunk[16384];
  bool eof = false;
  for (;;) {
    const ssize_t n = ::recv(c.fd, chunk, sizeof chunk, 0);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK)) break;
    if (n <= 0) {
      eof = true;
      break;
    }
    if (c.lingering) {
      c.lingered_bytes += static_cast<std::size_t>(n);
      if (c.lingered_bytes > kLingerBytes) eof = true;
      if (eof) break;
      continue;
    }
    if (c.buffer.empty()) c.deadline = Clock::now() + options_.header_timeout;  // the head's clock starts
    c.buffer.append(chunk, static_cast<std::size_t>(n));
    if (c.buffer.size() > options_.limits.max_head_bytes + sizeof chunk) break;  // enough to judge the head
  }
  const int fd = c.fd;
  if (!c.lingering && !c.buffer.empty()) {
    HeadRefusal refusal;
    const HeadParse parsed = parse_request_head(c.buffer, options_.limits, c.head, refusal);
    if (parsed == HeadParse::kRefused) {
      refuse(c, refusal.status, refusal.detail);
    } else if (parsed == HeadParse::kComplete) {
      return hand_to_worker(take_waiting(fd));
    }
  }
  if (eof) close_connection(take_waiting(fd));
}

void ConnectionFront::expire(Clock::time_point now) {
  std::vector<int> due;
  for (const auto& [fd, c] : waiting_)
    if (c->deadline <= now) due.push_back(fd);
  for (int fd : due) {
    Connection& c = *waiting_[fd];
    if (!c.lingering && !c.buffer.empty()) {  // a head that did not arrive in time
      refuse(c, 408,
             "the request head did not arrive within " +
                 std::to_string(options_.header_timeout.count() / 1000) + " s");
      continue;
    }
    close_connection(take_waiting(fd));
  }
}

void ConnectionFront::poll_loop() {
  epoll_event events[64];
  while (!stopping_) {
    take_incoming();
    auto next = Clock::now() + std::chrono::seconds(1);
    for (const auto& [fd, c] : waiting_) next = std::min(next, c->deadline);
    const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(next - Clock::now()).count();
    const int n = epoll_wait(epoll_fd_, events, 64, static_cast<int>(std::max<int64_t>(0, wait) + 1));
    for (int i = 0; i < n; ++i) {
      if (events[i].data.fd == wake_fd_) {
        uint64_t count = 0;
        [[maybe_unused]] const ssize_t r = ::read(wake_fd_, &count, sizeof count);
        continue;
      }
      auto it = waiting_.find(events[i].data.fd);
      if (it != waiting_.end()) on_readable(*it->second);
    }
    expire(Clock::now());
  }
  take_incoming();
  for (auto& [fd, c] : waiting_) {
    epoll_ctl(epoll_fd_, EPOLL_CTL_DEL, fd, nullptr);
    close_connection(std::move(c));
  }
  waiting_.clear();
}

void ConnectionFront::give_back(std::unique_ptr<Connection> c) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    incoming_.push_back(std::move(c));
  }
  wake_poller();
}

// Serves the request whose head is in c->buffer, then any whole head pipelined behind it, in
// order; then gives the connection back to the poller (or closes it).
void ConnectionFront::serve_until_idle(std::unique_ptr<Connection> c) {
  for (;;) {
    const AfterRequest after = serve_(*c);
    if (after == AfterRequest::kClose) return close_connection(std::move(c));
    if (after == AfterRequest::kLingerClose || stopping_) {
      start_linger(*c);
      return give_back(std::move(c));
    }
    HeadRefusal refusal;
    const HeadParse next = c->buffer.empty()
                               ? HeadParse::kIncomplete
                               : parse_request_head(c->buffer, options_.limits, c->head, refusal);
    if (next == HeadParse::kComplete) continue;
    if (next == HeadParse::kRefused)
      refuse(*c, refusal.status, refusal.detail);
    else
      c->deadline = Clock::now() + (c->buffer.empty() ? options_.idle_timeout : options_.header_timeout);
    return give_back(std::move(c));
  }
}

void ConnectionFront::worker_loop() {
  for (;;) {
    std::unique_ptr<Connection> c;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      ready_cv_.wait(lock, [&] { return stopping_ || !ready_.empty(); });
      if (ready_.empty()) return;
      c = std::move(ready_.front());
      ready_.pop_front();
      serving_.insert(c.get());
    }
    Connection* serving = c.get();
    serve_until_idle(std::move(c));
    std::lock_guard<std::mutex> lock(mutex_);
    serving_.erase(serving);
    if (serving_.empty()) idle_cv_.notify_all();
  }
}

void ConnectionFront::stop(Clock::time_point deadline) {
  if (stopping_.exchange(true)) return;
  wake_poller();
  if (poller_.joinable()) poller_.join();
  std::deque<std::unique_ptr<Connection>> unserved;
  {
    std::unique_lock<std::mutex> lock(mutex_);
    unserved.swap(ready_);
    ready_cv_.notify_all();
  }
  for (auto& c : unserved) close_connection(std::move(c));
  {
    std::unique_lock<std::mutex> lock(mutex_);
    if (!idle_cv_.wait_until(lock, deadline, [&] { return serving_.empty(); }))
      for (Connection* c : serving_) ::shutdown(c->fd, SHUT_RDWR);  // a stalled read or write ends now
  }
  for (std::thread& t : workers_) t.join();
  workers_.clear();
  std::vector<std::unique_ptr<Connection>> left;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    left.swap(incoming_);
  }
  for (auto& c : left) close_connection(std::move(c));
}

}  // namespace mds
