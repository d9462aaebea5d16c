#include "http_server.h"

#include "connection_front.h"
#include "log.h"
#include "route.h"

#include <httplib.h>

#include <dirent.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>

#include <chrono>
#include <random>
#include <regex>

namespace mds {

namespace {

using SteadyClock = std::chrono::steady_clock;

// The route a request names (HEAD is GET without the body), or null.
const RouteSpec* find_route(const std::string& method, const std::string& path) {
  static const std::vector<std::regex> patterns = [] {
    std::vector<std::regex> out;
    for (const RouteSpec* r : all_routes()) out.emplace_back(r->regex);
    return out;
  }();
  const std::string& as = method == "HEAD" ? std::string("GET") : method;
  for (std::size_t i = 0; i < all_routes().size(); ++i)
    if (as == all_routes()[i]->method && std::regex_match(path, patterns[i])) return all_routes()[i];
  return nullptr;
}

std::string request_id(const httplib::Request& req) {
  const std::string given = req.get_header_value("X-Request-Id");
  const bool usable =
      !given.empty() && given.size() <= 64 && std::all_of(given.begin(), given.end(), [](char c) {
        return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_';
      });
  if (usable) return given;
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

// The request being served on this thread, with the framing the front decided: cpp-httplib
// reads the head the front already checked, then at most the body's own bytes, then EOF, so
// that nothing past the message is ever parsed as part of it. Socket reads and writes wait at
// most the I/O timeout each; a body must also keep an average of kMinBodyRate after its first
// kRateGrace, or the connection is dropped (a client trickling bytes holds a thread).
class FramedStream final : public httplib::Stream {
 public:
  static constexpr double kMinBodyRate = 1024;  // bytes per second
  static constexpr std::chrono::seconds kRateGrace{10};

  FramedStream(Connection& c, std::chrono::seconds io_timeout)
      : c_(c),
        io_timeout_ms_(static_cast<int>(io_timeout.count() * 1000)),
        pos_(c.head.skipped),
        head_left_(c.head.head_bytes),
        length_left_(c.head.content_length) {}
  ~FramedStream() override { c_.buffer.erase(0, pos_); }

  bool is_readable() const override { return pos_ < c_.buffer.size() || wait(POLLIN); }
  bool is_writable() const override { return wait(POLLOUT); }
  ssize_t read(char* ptr, size_t size) override;
  ssize_t write(const char* ptr, size_t size) override;
  void get_remote_ip_and_port(std::string& ip, int& port) const override {
    ip = c_.remote_ip, port = c_.remote_port;
  }
  void get_local_ip_and_port(std::string& ip, int& port) const override {
    ip = c_.local_ip, port = c_.local_port;
  }
  socket_t socket() const override { return c_.fd; }

  bool body_done() const {
    return c_.head.framing == BodyFraming::kNone ||
           (c_.head.framing == BodyFraming::kLength && length_left_ == 0) || chunks_.done();
  }
  bool broken() const { return broken_; }
  bool has_body() const { return c_.head.framing != BodyFraming::kNone; }
  bool handler_ran = false;  // one of our handlers took the request (not a refusal by httplib itself)
  bool body_failed = false;  // the body did not decode (Content-Encoding, multipart): its end is unknown
  bool close_after = false;  // the answer says Connection: close
  // The client closed its side (or the connection failed): nobody waits for the answer.
  bool peer_closed() const {
    pollfd p{c_.fd, POLLRDHUP, 0};
    return ::poll(&p, 1, 0) > 0 && (p.revents & (POLLRDHUP | POLLHUP | POLLERR));
  }

 private:
  bool wait(short events) const {
    pollfd p{c_.fd, events, 0};
    return ::poll(&p, 1, io_timeout_ms_) > 0 && !(p.revents & (POLLERR | POLLNVAL));
  }
  bool fill();
  ssize_t take(char* ptr, std::size_t n) {
    std::memcpy(ptr, c_.buffer.data() + pos_, n);
    pos_ += n;
    return static_cast<ssize_t>(n);
  }

  Connection& c_;
  int io_timeout_ms_;
  std::size_t pos_;  // bytes of c_.buffer read so far (empty lines before the request are skipped)
  std::size_t head_left_;
  uint64_t length_left_;
  ChunkedBodyChecker chunks_;
  bool broken_ = false;
  std::size_t body_bytes_ = 0;
  std::optional<SteadyClock::time_point> body_started_;
};

bool FramedStream::fill() {
  if (pos_ == c_.buffer.size()) c_.buffer.clear(), pos_ = 0;
  if (!body_started_) body_started_ = SteadyClock::now();
  const double elapsed = std::chrono::duration<double>(SteadyClock::now() - *body_started_).count();
  if (elapsed > kRateGrace.count() && body_bytes_ < kMinBodyRate * elapsed) return false;
  char chunk[65536];
  for (;;) {
    const ssize_t n = ::recv(c_.fd, chunk, sizeof chunk, 0);
    if (n > 0) {
      c_.buffer.append(chunk, static_cast<std::size_t>(n));
      body_bytes_ += static_cast<std::size_t>(n);
      return true;
    }
    if (n == 0 || (errno != EAGAIN && errno != EWOULDBLOCK && errno != EINTR)) return false;
    if (errno != EINTR && !wait(POLLIN)) return false;
  }
}

ssize_t FramedStream::read(char* ptr, size_t size) {
  if (head_left_ > 0) {  // the head is in the buffer already (the front parsed it there)
    const std::size_t n = std::min({size, head_left_, c_.buffer.size() - pos_});
    head_left_ -= n;
    return take(ptr, n);
  }
  if (broken_) return -1;
  if (body_done()) return 0;
  if (pos_ == c_.buffer.size() && !fill()) {
    broken_ = true;
    return -1;
  }
  std::size_t n = std::min(size, c_.buffer.size() - pos_);
  if (c_.head.framing == BodyFraming::kLength) {
    n = static_cast<std::size_t>(std::min<uint64_t>(n, length_left_));
    length_left_ -= n;
  } else {
    n = chunks_.feed(c_.buffer.data() + pos_, n);
    if (chunks_.failed()) {
      broken_ = true;
      return -1;
    }
  }
  return take(ptr, n);
}

ssize_t FramedStream::write(const char* ptr, size_t size) {
  std::size_t sent = 0;
  while (sent < size) {
    const ssize_t n = ::send(c_.fd, ptr + sent, size - sent, MSG_NOSIGNAL);
    if (n > 0) {
      sent += static_cast<std::size_t>(n);
    } else if (n < 0 && errno == EINTR) {
      continue;
    } else if (n < 0 && (errno == EAGAIN || errno == EWOULDBLOCK) && wait(POLLOUT)) {
      continue;
    } else {
      broken_ = true;
      return -1;
    }
  }
  return static_cast<ssize_t>(size);
}

thread_local FramedStream* current_stream = nullptr;

// httplib hands each accepted socket to its task queue; ours runs the hand-over at once, on the
// accepting thread: the socket goes to the front, which never blocks.
class InlineTaskQueue final : public httplib::TaskQueue {
 public:
  void enqueue(std::function<void()> fn) override { fn(); }
  void shutdown() override {}
};

// A limited number of threads for long-held requests; the rest stay free for short ones.
class LongRequestSlots {
 public:
  explicit LongRequestSlots(int slots) : free_(slots) {}
  // A slot held until the returned pointer's last copy is gone; null when none is free.
  std::shared_ptr<void> acquire() {
    if (free_.fetch_sub(1) <= 0) {
      ++free_;
      return nullptr;
    }
    return std::shared_ptr<void>(static_cast<void*>(this),
                                 [](void* self) { ++static_cast<LongRequestSlots*>(self)->free_; });
  }

 private:
  std::atomic<int> free_;
};

}  // namespace

namespace {

void apply(const ApiResponse& from, httplib::Response& to, Metrics& metrics,
           std::shared_ptr<void> hold = nullptr) {
  to.status = from.status;
  for (const auto& [k, v] : from.headers) to.set_header(k, v);
  if (from.stream) {
    // `hold` (a long-request slot) lives as long as the provider, until the stream has ended.
    to.set_chunked_content_provider(from.content_type,
                                    [stream = from.stream, hold](size_t, httplib::DataSink& sink) {
                                      stream([&sink](const std::string& chunk) {
                                        return sink.is_writable() && sink.write(chunk.data(), chunk.size());
                                      });
                                      sink.done();
                                      return true;
                                    });
  } else if (from.source) {
    // One buffer per download, reused for every piece.
    auto chunk = std::make_shared<std::string>();
    to.set_content_provider(
        from.source->size(), from.content_type,
        [source = from.source, hold, chunk, &metrics](size_t offset, size_t length, httplib::DataSink& sink) {
          chunk->clear();
          if (!source->read(offset, std::min<std::size_t>(length, 256u << 10), *chunk)) return false;
          metrics.bytes_out += chunk->size();
          return sink.write(chunk->data(), chunk->size());
        });
  } else if (!from.content_type.empty()) {
    to.set_content(from.body, from.content_type);
  }
}

// The Content-Length a request declares, 0 when it has none (the front checked it is digits).
std::size_t declared_length(const httplib::Request& req) {
  return std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10);
}

ApiResponse unauthorized() {
  ApiResponse res = problem_response(
      make_problem(401, "this server requires an API key: send Authorization: Bearer KEY or X-API-Key: KEY"));
  res.headers.emplace_back("WWW-Authenticate", "Bearer");
  return res;
}

ApiResponse busy() {
  ApiResponse res = problem_response(make_problem(
      503,
      "every thread for long requests (uploads, downloads, event streams) is busy; retry shortly, or poll GET /v1/jobs/{id}"));
  res.headers.emplace_back("Retry-After", "2");
  return res;
}

ApiRequest plain_request(const httplib::Request& req) {
  ApiRequest r;
  r.path = req.path;
  if (req.matches.size() > 1) r.id = req.matches[1];
  for (const auto& [k, v] : req.params) r.fields.emplace(k, v);
  for (const auto& [k, v] : req.headers) {
    std::string lower = k;
    std::transform(lower.begin(), lower.end(), lower.begin(),
                   [](unsigned char c) { return std::tolower(c); });
    r.headers[lower] = v;
  }
  r.body_type = req.get_header_value("Content-Type");
  if (FramedStream* stream = current_stream) r.client_gone = [stream] { return stream->peer_closed(); };
  return r;
}

// cpp-httplib 0.11.4 listens with a backlog of 5: a burst of connections (16 pipelines at once)
// overflows it (TcpExtListenOverflows) and some clients see their connection dropped. Calling
// listen() again on the bound socket raises the backlog; the socket is found by its port.
void raise_listen_backlog(int port) {
  DIR* fds = opendir("/proc/self/fd");
  if (fds == nullptr) return;
  while (const dirent* entry = readdir(fds)) {
    const int fd = std::atoi(entry->d_name);
    if (fd <= 2) continue;
    int listening = 0;
    socklen_t len = sizeof listening;
    sockaddr_storage addr{};
    socklen_t addr_len = sizeof addr;
    if (getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) continue;
    if (getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &addr_len) != 0) continue;
    const int bound = addr.ss_family == AF_INET6 ? ntohs(reinterpret_cast<sockaddr_in6*>(&addr)->sin6_port)
                                                 : ntohs(reinterpret_cast<sockaddr_in*>(&addr)->sin_port);
    if (bound == port) ::listen(fd, SOMAXCONN);
  }
  closedir(fds);
}

FrontOptions front_options(const ServerConfig& c) {
  FrontOptions o;
  o.threads = c.http_threads;
  o.max_connections = c.max_connections;
  o.max_connections_per_client = c.max_connections_per_client;
  o.header_timeout = std::chrono::seconds(c.header_timeout_seconds);
  o.idle_timeout = std::chrono::seconds(c.idle_timeout_seconds);
  return o;
}

}  // namespace

std::string HttpServer::route_list() {
  std::string out;
  for (const RouteSpec* r : all_routes()) out += std::string(r->method) + " " + r->openapi_path + "\n";
  return out;
}

// cpp-httplib's server with its connection handling replaced: accepted sockets go to the front
// (connection_front.h), whose workers call httplib's own request processing on a FramedStream.
class HttpServer::Impl final : public httplib::Server {
 public:
  Impl(const ServerConfig& c, Api& a, Metrics& m)
      : config(c),
        api(a),
        metrics(m),
        long_slots(c.http_threads - reserved_http_threads(c.http_threads)),
        front(
            front_options(c), [this](Connection& conn) { return serve(conn); },
            [this](const FrontRefusal& r) { log_refusal(r); }) {}

  const ServerConfig& config;
  Api& api;
  Metrics& metrics;
  LongRequestSlots long_slots;
  ConnectionFront front;
  int bound_port = -1;
  static constexpr std::size_t kRequestsPerConnection = 100;

  void configure();

 private:
  bool process_and_close_socket(socket_t sock) override {
    front.adopt(sock);
    return true;
  }
  AfterRequest serve(Connection& c);
  void log_refusal(const FrontRefusal& r);
  std::optional<Problem> read_body(const httplib::Request& req, const httplib::ContentReader& reader,
                                   ApiRequest& r, bool drop_all);
  std::string too_large(std::size_t declared) const;
  void handle(const RouteSpec& route, const httplib::Request& req, httplib::Response& res,
              const httplib::ContentReader* reader);
  HandlerResponse pre_route(const httplib::Request& req, httplib::Response& res);
  void log(const httplib::Request& req, const httplib::Response& res);
};

AfterRequest HttpServer::Impl::serve(Connection& c) {
  FramedStream stream(c, std::chrono::seconds(config.io_timeout_seconds));
  current_stream = &stream;
  const bool last = c.requests + 1 >= kRequestsPerConnection || front.stopping();
  bool client_said_close = false, answered = false;
  try {
    answered = process_request(stream, last, client_said_close, nullptr);
  } catch (const std::exception& e) {  // a logger or handler that threw outside httplib's own catch
    log_error(std::string("request handling threw: ") + e.what());
  } catch (...) {
    log_error("request handling threw");
  }
  current_stream = nullptr;
  ++c.requests;
  if (!answered || stream.broken() || last || client_said_close) return AfterRequest::kClose;
  return stream.close_after ? AfterRequest::kLingerClose : AfterRequest::kKeepAlive;
}

void HttpServer::Impl::log_refusal(const FrontRefusal& r) {
  metrics.count_request("connection", r.status);
  log_request({{"request_id", "-"},
               {"method", "-"},
               {"path", "-"},
               {"status", r.status},
               {"bytes", 0},
               {"remote", r.remote_ip},
               {"detail", r.detail}});
}

std::string HttpServer::Impl::too_large(std::size_t declared) const {
  return (declared > 0 ? "the body (" + std::to_string(declared) + " bytes) is"
                       : std::string("the body is")) +
         " larger than the limit of " + std::to_string(config.max_upload_bytes) +
         " bytes (counted after decompression); use a smaller mesh or ask the operator to raise --max-upload-bytes";
}

// Reads the body (raw, or the multipart "file" part and form fields) counting every byte after
// decoding, so chunked and gzip bodies meet the same limit; returns why it is refused. Past the
// limit the rest is still read and dropped: the client, still sending, then gets to read the
// 413 (closing a socket with unread input resets the connection, and most clients report a
// write error instead of the answer). Decompressing is the one costly part of dropping, so a
// compressed body stops being read kDrainCompressed bytes past the limit (the front then closes
// the connection after the answer). `drop_all`: refused already (no key); only read and dropped.
std::optional<Problem> HttpServer::Impl::read_body(const httplib::Request& req,
                                                   const httplib::ContentReader& reader, ApiRequest& r,
                                                   bool drop_all) {
  static constexpr std::size_t kDrainCompressed = 64u << 20;
  std::size_t total = 0;
  std::optional<Problem> refusal;
  if (drop_all) refusal = make_problem(401, "refused before its body");
  if (!refusal && declared_length(req) > config.max_upload_bytes)
    refusal = make_problem(413, too_large(declared_length(req)));
  auto keep = [&](std::size_t n) {
    total += n;
    if (total > config.max_upload_bytes && !refusal) refusal = make_problem(413, too_large(0));
    if (refusal) std::string().swap(r.body);
    return !refusal;
  };
  const bool compressed = !req.get_header_value("Content-Encoding").empty();
  auto go_on = [&] { return !refusal || !compressed || total <= config.max_upload_bytes + kDrainCompressed; };
  bool read = true;
  if (req.is_multipart_form_data()) {
    r.multipart = true;
    auto field = r.fields.end();
    int file_parts = 0;
    read = reader(
        [&](const httplib::MultipartFormData& item) {
          field = r.fields.end();
          if (item.name == "file") {
            if (++file_parts > 1 && !refusal)
              refusal = make_problem(400, "the form has several 'file' parts; send one mesh per job");
            r.filename = item.filename;
            r.body_type = item.content_type;
          } else {
            field = r.fields.emplace(item.name, std::string());
          }
          return true;
        },
        [&](const char* data, size_t n) {
          if (!keep(n)) return go_on();
          std::string& into = field == r.fields.end() ? r.body : field->second;
          into.append(data, n);
          if (field != r.fields.end() && into.size() > 1024 && !refusal)
            refusal = make_problem(400, "form field '" + field->first.substr(0, 64) +
                                            "' is longer than 1024 bytes; form fields are short parameters");
          return go_on();
        });
  } else {
    read = reader([&](const char* data, size_t n) {
      if (keep(n)) r.body.append(data, n);
      return go_on();
    });
  }
  metrics.bytes_in += total;
  // Not stopped by us, nor skipped whole by httplib for its declared length: the body broke off
  // or did not decode.
  if (!read && go_on() && declared_length(req) <= config.max_upload_bytes) {
    if (current_stream) current_stream->body_failed = true;
    if (!refusal || refusal->status == 401)
      refusal =
          make_problem(400,
                       "the body could not be read to its end: it broke off, or its Content-Encoding or "
                       "multipart framing does not decode");
  }
  return refusal;
}

void HttpServer::Impl::handle(const RouteSpec& route, const httplib::Request& req, httplib::Response& res,
                              const httplib::ContentReader* reader) {
  if (current_stream) current_stream->handler_ran = true;
  std::shared_ptr<void> slot;
  if (route.long_held && !(slot = long_slots.acquire())) return apply(busy(), res, metrics);
  ApiRequest r = plain_request(req);
  if (reader) {
    // Without a valid key the body is dropped (read, as any refused body is) and the answer is 401.
    const bool authorized = api.authorized(r);
    const std::optional<Problem> refusal = read_body(req, *reader, r, !authorized);
    if (!authorized) return apply(unauthorized(), res, metrics);
    if (refusal) return apply(problem_response(*refusal), res, metrics);
  }
  apply(route.handler(api, r), res, metrics, slot);
}

// Before the body is read: request id, and the API key of every request except the probes and
// the uploads (which read their body before refusing it, see read_body).
httplib::Server::HandlerResponse HttpServer::Impl::pre_route(const httplib::Request& req,
                                                             httplib::Response& res) {
  res.set_header("X-Request-Id", request_id(req));
  const RouteSpec* route = find_route(req.method, req.path);
  if (route && (route->public_route || route->upload)) return HandlerResponse::Unhandled;
  if (api.authorized(plain_request(req))) return HandlerResponse::Unhandled;
  apply(unauthorized(), res, metrics);
  return HandlerResponse::Handled;
}

void HttpServer::Impl::log(const httplib::Request& req, const httplib::Response& res) {
  const RouteSpec* route = find_route(req.method, req.path);
  metrics.count_request(req.method + " " + (route ? route->openapi_path : "other"), res.status);
  log_request({{"request_id", res.get_header_value("X-Request-Id")},
               {"method", req.method},
               {"path", req.path},
               {"status", res.status},
               {"bytes", res.body.size()},
               {"remote", req.remote_addr}});
}

void HttpServer::Impl::configure() {
  new_task_queue = [] { return new InlineTaskQueue; };
  set_tcp_nodelay(true);
  set_keep_alive_timeout(config.idle_timeout_seconds);
  set_keep_alive_max_count(kRequestsPerConnection);
  // A declared length over the limit: httplib reads and drops the body and answers 413 (the
  // error handler words it); a client that sent "Expect: 100-continue" (curl does for large
  // bodies) is told at once and never sends it.
  set_payload_max_length(config.max_upload_bytes);
  set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Request-Id", request_id(req));
    if (!api.authorized(plain_request(req))) {
      apply(unauthorized(), res, metrics);
      return 401;
    }
    if (declared_length(req) <= config.max_upload_bytes) return 100;
    res.status = 413;  // the error handler writes the problem document
    return 413;
  });
  set_pre_routing_handler([this](const auto& req, auto& res) { return pre_route(req, res); });
  // An answer given before the body was read to its end closes the connection: the rest of
  // the body must never be read as a request. So does a body httplib refused itself (a
  // Content-Encoding or multipart framing that did not decode): where it ended is not known.
  set_post_routing_handler([](const httplib::Request&, httplib::Response& res) {
    FramedStream* s = current_stream;
    if (s && (!s->body_done() || s->body_failed || (s->has_body() && !s->handler_ran && res.status == 400))) {
      s->close_after = true;
      res.headers.erase("Keep-Alive");
      res.set_header("Connection", "close");
    }
  });
  set_logger([this](const auto& req, const auto& res) { log(req, res); });
  set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty() || res.content_provider_) return;
    std::string detail = "the request could not be processed";
    if (res.status == 404)
      detail = "no route " + req.method + " " + req.path.substr(0, 100) + "; see GET /v1/info";
    if (res.status == 413) detail = too_large(declared_length(req));
    if (res.status == 400 && current_stream && current_stream->broken())
      detail = "the body ended early, arrived too slowly or is not valid chunked encoding";
    apply(problem_response(make_problem(res.status, detail)), res, metrics);
  });
  set_exception_handler([this](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
    std::string what = "unknown error";
    try {
      if (ep) std::rethrow_exception(ep);
    } catch (const std::exception& e) {
      what = e.what();
    } catch (...) {
    }
    log_error("handler threw: " + what);
    res.headers.clear();
    apply(problem_response(make_problem(500, "internal error")), res, metrics);
  });
  for (const RouteSpec* row : all_routes()) {
    const RouteSpec& route = *row;
    const std::string method = route.method;
    if (route.upload) {
      Post(route.regex,
           [this, &route](const httplib::Request& req, httplib::Response& res,
                          const httplib::ContentReader& reader) { handle(route, req, res, &reader); });
      continue;
    }
    auto handler = [this, &route](const httplib::Request& req, httplib::Response& res) {
      handle(route, req, res, nullptr);
    };
    if (method == "DELETE")
      Delete(route.regex, handler);
    else
      Get(route.regex, handler);
  }
}

HttpServer::HttpServer(const ServerConfig& config, Api& api, Metrics& metrics)
    : impl_(std::make_unique<Impl>(config, api, metrics)) {
  impl_->configure();
}
HttpServer::~HttpServer() = default;

bool HttpServer::bind() {
  if (impl_->config.port == 0) {
    impl_->bound_port = impl_->bind_to_any_port(impl_->config.host);
  } else if (impl_->bind_to_port(impl_->config.host, impl_->config.port)) {
    impl_->bound_port = impl_->config.port;
  }
  if (impl_->bound_port > 0) raise_listen_backlog(impl_->bound_port);
  if (impl_->bound_port <= 0)
    log_error("cannot bind " + impl_->config.host + ":" + std::to_string(impl_->config.port));
  return impl_->bound_port > 0;
}

int HttpServer::port() const { return impl_->bound_port; }

void HttpServer::listen() {
  impl_->front.start();
  impl_->listen_after_bind();
}

void HttpServer::stop(std::chrono::steady_clock::time_point deadline) {
  impl_->stop();  // httplib: no new connections
  impl_->front.stop(deadline);
}

}  // namespace mds
