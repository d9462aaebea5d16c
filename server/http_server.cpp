#include "http_server.h"

#include "log.h"

#include <httplib.h>

#include <dirent.h>
#include <netinet/in.h>
#include <sys/socket.h>

#include <chrono>
#include <random>

namespace mds {

namespace {

using Clock = std::chrono::steady_clock;

bool public_route(const std::string& path) { return path == "/healthz" || path == "/readyz" || path == "/metrics"; }

// The route pattern of a path, for metrics labels (ids replaced by {id}).
std::string route_label(const std::string& method, const std::string& path) {
  std::string label = path;
  if (label.rfind("/v1/jobs/", 0) == 0) {
    const std::size_t end = label.find('/', 9);
    label = "/v1/jobs/{id}" + (end == std::string::npos ? std::string() : label.substr(end));
  }
  static const char* kKnown[] = {"/v1/jobs", "/v1/jobs/{id}", "/v1/jobs/{id}/events", "/v1/jobs/{id}/result",
                                 "/v1/denoise", "/v1/info", "/healthz", "/readyz", "/metrics"};
  for (const char* k : kKnown)
    if (label == k) return method + " " + label;
  return method + " other";
}

std::string request_id(const httplib::Request& req) {
  const std::string given = req.get_header_value("X-Request-Id");
  const bool usable = !given.empty() && given.size() <= 64 &&
                      std::all_of(given.begin(), given.end(), [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '-' || c == '_'; });
  if (usable) return given;
  static thread_local std::mt19937_64 rng{std::random_device{}()};
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(rng()));
  return buf;
}

void apply(const ApiResponse& from, httplib::Response& to) {
  to.status = from.status;
  for (const auto& [k, v] : from.headers) to.set_header(k, v);
  if (from.stream) {
    auto stream = from.stream;
    to.set_chunked_content_provider(from.content_type, [stream](size_t, httplib::DataSink& sink) {
      stream([&sink](const std::string& chunk) { return sink.is_writable() && sink.write(chunk.data(), chunk.size()); });
      sink.done();
      return true;
    });
  } else if (!from.content_type.empty()) {
    to.set_content(from.body, from.content_type);
  }
}

// The Content-Length a request declares, 0 when it has none.
std::size_t declared_length(const httplib::Request& req) {
  return std::strtoull(req.get_header_value("Content-Length").c_str(), nullptr, 10);
}

ApiResponse unauthorized() {
  ApiResponse res = problem_response(make_problem(401, "this server requires an API key: send Authorization: Bearer KEY or X-API-Key: KEY"));
  res.headers.emplace_back("WWW-Authenticate", "Bearer");
  return res;
}

ApiRequest plain_request(const httplib::Request& req) {
  ApiRequest r;
  r.path = req.path;
  if (req.matches.size() > 1) r.id = req.matches[1];
  for (const auto& [k, v] : req.params) r.fields.emplace(k, v);
  for (const auto& [k, v] : req.headers) {
    std::string lower = k;
    std::transform(lower.begin(), lower.end(), lower.begin(), [](unsigned char c) { return std::tolower(c); });
    r.headers[lower] = v;
  }
  r.body_type = req.get_header_value("Content-Type");
  return r;
}

// Every route the server registers: the OpenAPI path (checked against proto/openapi.yaml by
// the tests through --print-routes), the pattern httplib matches and the handler.
struct RouteSpec {
  const char* method;
  const char* openapi_path;
  const char* regex;
  ApiResponse (Api::*handler)(const ApiRequest&);
  bool upload;
};
const RouteSpec kRoutes[] = {
    {"POST", "/v1/jobs", "/v1/jobs", &Api::submit_job, true},
    {"POST", "/v1/denoise", "/v1/denoise", &Api::denoise_sync, true},
    {"GET", "/v1/jobs/{id}", R"(/v1/jobs/([^/]+))", &Api::get_job, false},
    {"DELETE", "/v1/jobs/{id}", R"(/v1/jobs/([^/]+))", &Api::delete_job, false},
    {"GET", "/v1/jobs/{id}/events", R"(/v1/jobs/([^/]+)/events)", &Api::job_events, false},
    {"GET", "/v1/jobs/{id}/result", R"(/v1/jobs/([^/]+)/result)", &Api::job_result, false},
    {"GET", "/v1/info", "/v1/info", &Api::info, false},
    {"GET", "/healthz", "/healthz", &Api::healthz, false},
    {"GET", "/readyz", "/readyz", &Api::readyz, false},
    {"GET", "/metrics", "/metrics", &Api::metrics, false},
};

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

}  // namespace

std::string HttpServer::route_list() {
  std::string out;
  for (const RouteSpec& r : kRoutes) out += std::string(r.method) + " " + r.openapi_path + "\n";
  return out;
}

struct HttpServer::Impl {
  const ServerConfig& config;
  Api& api;
  Metrics& metrics;
  httplib::Server server;
  int bound_port = -1;

  Impl(const ServerConfig& c, Api& a, Metrics& m) : config(c), api(a), metrics(m) {}

  // Reads the body (raw, or the multipart "file" part and form fields) counting every byte
  // after decoding, so chunked and gzip bodies meet the same limit; returns why it is refused,
  // or "". Past the limit the rest is still read and dropped: the client, still sending, then
  // gets to read the 413 (closing a socket with unread input resets the connection, and most
  // clients report a write error instead of the answer), and the connection stays in step (an
  // unread body would be parsed as the next request). Decompressing is the one costly part of
  // dropping, so a compressed body stops being read kDrainCompressed bytes past the limit.
  // (httplib itself drops a body whose declared Content-Length is over the limit, see configure.)
  static constexpr std::size_t kDrainCompressed = 64u << 20;
  std::string too_large(std::size_t declared) const {
    return (declared > 0 ? "the body (" + std::to_string(declared) + " bytes) is" : std::string("the body is")) +
           " larger than the limit of " + std::to_string(config.max_upload_bytes) +
           " bytes (counted after decompression); use a smaller mesh or ask the operator to raise --max-upload-bytes";
  }
  // `drop_all`: the request is refused already (no key); the body is only read and dropped.
  std::string read_body(const httplib::Request& req, const httplib::ContentReader& reader, ApiRequest& r,
                        bool drop_all) {
    std::size_t total = 0;
    std::string refusal;  // why the body is refused, once it is ("" = not yet)
    if (drop_all) refusal = "refused before its body";
    if (refusal.empty() && declared_length(req) > config.max_upload_bytes) refusal = too_large(declared_length(req));
    auto keep = [&](std::size_t n) {
      total += n;
      if (total > config.max_upload_bytes && refusal.empty()) refusal = too_large(0);
      if (!refusal.empty()) std::string().swap(r.body);
      return refusal.empty();
    };
    const bool compressed = !req.get_header_value("Content-Encoding").empty();
    auto go_on = [&] { return refusal.empty() || !compressed || total <= config.max_upload_bytes + kDrainCompressed; };
    if (req.is_multipart_form_data()) {
      r.multipart = true;
      auto field = r.fields.end();
      reader(
          [&](const httplib::MultipartFormData& item) {
            field = r.fields.end();
            if (item.name == "file") {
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
            if (field != r.fields.end() && into.size() > 1024 && refusal.empty())
              refusal = "form field '" + field->first.substr(0, 64) + "' is longer than 1024 bytes; form fields are short parameters";
            return go_on();
          });
    } else {
      reader([&](const char* data, size_t n) {
        if (keep(n)) r.body.append(data, n);
        return go_on();
      });
    }
    metrics.bytes_in += total;
    return refusal;
  }

  void upload_route(const char* pattern, ApiResponse (Api::*handler)(const ApiRequest&)) {
    server.Post(pattern, [this, handler](const httplib::Request& req, httplib::Response& res,
                                         const httplib::ContentReader& reader) {
      ApiRequest r = plain_request(req);
      // Without a valid key the body is dropped (read, as any refused body is) and the answer is 401.
      const bool authorized = api.authorized(r);
      const std::string refusal = read_body(req, reader, r, !authorized);
      if (!authorized) return apply(unauthorized(), res);
      apply(refusal.empty() ? (api.*handler)(r) : problem_response(make_problem(413, refusal)), res);
    });
  }

  void get_route(const char* pattern, ApiResponse (Api::*handler)(const ApiRequest&)) {
    server.Get(pattern, [this, handler](const httplib::Request& req, httplib::Response& res) {
      apply((api.*handler)(plain_request(req)), res);
    });
  }

  void register_routes() {
    for (const RouteSpec& r : kRoutes) {
      if (r.upload) {
        upload_route(r.regex, r.handler);
      } else if (std::string(r.method) == "DELETE") {
        server.Delete(r.regex, [this, h = r.handler](const httplib::Request& req, httplib::Response& res) {
          apply((api.*h)(plain_request(req)), res);
        });
      } else {
        get_route(r.regex, r.handler);
      }
    }
  }

  // Before the body is read: request id, and the API key of requests without a body.
  httplib::Server::HandlerResponse pre_route(const httplib::Request& req, httplib::Response& res) {
    res.set_header("X-Request-Id", request_id(req));
    // A request with a body is left to its route, which reads the body before refusing it, so
    // that the connection stays in step (see read_body); upload routes check the key there.
    const bool has_body = declared_length(req) > 0 || req.has_header("Transfer-Encoding");
    if (!public_route(req.path) && !api.authorized(plain_request(req)) && !(has_body && req.method == "POST")) {
      apply(unauthorized(), res);
      return httplib::Server::HandlerResponse::Handled;
    }
    return httplib::Server::HandlerResponse::Unhandled;
  }

  void log(const httplib::Request& req, const httplib::Response& res) {
    const std::string id = res.get_header_value("X-Request-Id");
    metrics.count_request(route_label(req.method, req.path), res.status);
    log_request({{"request_id", id}, {"method", req.method}, {"path", req.path}, {"status", res.status},
                 {"bytes", res.body.size()}, {"remote", req.remote_addr}});
  }

  void configure() {
    const int threads = config.http_threads;
    server.new_task_queue = [threads] { return new httplib::ThreadPool(threads); };
    server.set_tcp_nodelay(true);
    server.set_read_timeout(60);
    server.set_write_timeout(60);
    server.set_keep_alive_timeout(10);
    // A declared length over the limit: httplib reads and drops the body and answers 413 (the
    // error handler words it); a client that sent "Expect: 100-continue" (curl does for large
    // bodies) is told at once and never sends it.
    server.set_payload_max_length(config.max_upload_bytes);
    server.set_expect_100_continue_handler([this](const httplib::Request& req, httplib::Response& res) {
      res.set_header("X-Request-Id", request_id(req));
      if (!api.authorized(plain_request(req))) {
        apply(unauthorized(), res);
        return 401;
      }
      if (declared_length(req) <= config.max_upload_bytes) return 100;
      res.status = 413;  // the error handler writes the problem document
      return 413;
    });
    server.set_pre_routing_handler([this](const auto& req, auto& res) { return pre_route(req, res); });
    server.set_logger([this](const auto& req, const auto& res) { log(req, res); });
    server.set_error_handler([this](const httplib::Request& req, httplib::Response& res) {
      if (!res.body.empty()) return;
      std::string detail = "the request could not be processed";
      if (res.status == 404) detail = "no route " + req.method + " " + req.path.substr(0, 100) + "; see GET /v1/info";
      if (res.status == 413) detail = too_large(declared_length(req));
      apply(problem_response(make_problem(res.status, detail)), res);
    });
    server.set_exception_handler([](const httplib::Request&, httplib::Response& res, std::exception_ptr ep) {
      std::string what = "unknown error";
      try {
        if (ep) std::rethrow_exception(ep);
      } catch (const std::exception& e) {
        what = e.what();
      } catch (...) {
      }
      log_error("handler threw: " + what);
      apply(problem_response(make_problem(500, "internal error")), res);
    });
    register_routes();
  }
};

HttpServer::HttpServer(const ServerConfig& config, Api& api, Metrics& metrics)
    : impl_(std::make_unique<Impl>(config, api, metrics)) {
  impl_->configure();
}
HttpServer::~HttpServer() = default;

bool HttpServer::bind() {
  if (impl_->config.port == 0) {
    impl_->bound_port = impl_->server.bind_to_any_port(impl_->config.host);
  } else if (impl_->server.bind_to_port(impl_->config.host, impl_->config.port)) {
    impl_->bound_port = impl_->config.port;
  }
  if (impl_->bound_port > 0) raise_listen_backlog(impl_->bound_port);
  if (impl_->bound_port <= 0) log_error("cannot bind " + impl_->config.host + ":" + std::to_string(impl_->config.port));
  return impl_->bound_port > 0;
}

int HttpServer::port() const { return impl_->bound_port; }
void HttpServer::listen() { impl_->server.listen_after_bind(); }
void HttpServer::stop() { impl_->server.stop(); }

}  // namespace mds
