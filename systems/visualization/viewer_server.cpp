#include "dac/systems/visualization/viewer_server.h"

#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <deque>
#include <functional>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <vector>

#include <httplib.h>
#include <sodium.h>
#include <nlohmann/json.hpp>

#include "dac/systems/visualization/viewer_page.h"

namespace dac::visualization {

namespace {

using Message = std::shared_ptr<const std::string>;  // one SSE event, ready to write

enum class Kind { kScene, kCloud, kSurface, kFrame, kOther };

Kind KindOf(std::string_view type) {
  if (type == "scene") return Kind::kScene;
  if (type == "cloud") return Kind::kCloud;
  if (type == "surface") return Kind::kSurface;
  if (type == "frame") return Kind::kFrame;
  return Kind::kOther;
}

// "data: <line>\n" per line of the message, then a blank line (the SSE framing).
Message MakeEvent(const std::string& json) {
  std::string e;
  e.reserve(json.size() + 16);
  std::size_t start = 0;
  while (true) {
    const std::size_t end = json.find('\n', start);
    e += "data: ";
    e.append(json, start, end == std::string::npos ? std::string::npos : end - start);
    e += '\n';
    if (end == std::string::npos) break;
    start = end + 1;
  }
  e += '\n';
  return std::make_shared<const std::string>(std::move(e));
}

// httplib's pool whose threads lower their own priority (nice) before their first task.
class NicePool final : public httplib::ThreadPool {
 public:
  NicePool(std::size_t threads, int nice) : httplib::ThreadPool(threads), nice_(nice) {}
  void enqueue(std::function<void()> fn) override {
    httplib::ThreadPool::enqueue([fn = std::move(fn), nice = nice_] {
      thread_local const bool niced =
          nice > 0 && setpriority(PRIO_PROCESS, static_cast<id_t>(gettid()), nice) == 0;
      static_cast<void>(niced);
      fn();
    });
  }

 private:
  int nice_;
};

// One connected /events client: its bounded queue, drained by its server thread.
struct Client {
  struct Entry {
    Kind kind;
    Message event;
  };
  std::mutex mutex;
  std::condition_variable ready;
  std::deque<Entry> queue;
  bool closed = false;  // the stream ended (client gone or server stopping)
};

bool IsLoopback(const std::string& address) {
  return address.rfind("127.", 0) == 0 || address == "localhost" || address == "::1";
}

/// 32 hex digits from libsodium's CSPRNG.
std::string RandomToken() {
  if (sodium_init() < 0) throw std::runtime_error("ViewerServer: libsodium failed to initialise");
  unsigned char bytes[16];
  randombytes_buf(bytes, sizeof bytes);
  char hex[2 * sizeof bytes + 1];
  sodium_bin2hex(hex, sizeof hex, bytes, sizeof bytes);
  return hex;
}

bool SameToken(std::string_view a, const std::string& b) {
  return a.size() == b.size() && sodium_memcmp(a.data(), b.data(), b.size()) == 0;
}

constexpr std::string_view kCookie = "dac_viewer_token=";

/// The value of the cookie dac_viewer_token in a Cookie header, "" without one.
std::string_view CookieToken(std::string_view header) {
  std::size_t at = 0;
  while (at < header.size()) {
    while (at < header.size() && (header[at] == ' ' || header[at] == ';')) ++at;
    const std::size_t end = std::min(header.find(';', at), header.size());
    const std::string_view pair = header.substr(at, end - at);
    if (pair.substr(0, kCookie.size()) == kCookie) return pair.substr(kCookie.size());
    at = end;
  }
  return {};
}

}  // namespace

struct ViewerServer::Impl {
  ViewerServerOptions options;
  httplib::Server server;
  std::thread thread;
  int port = 0;
  std::atomic<bool> stopping{false};
  std::mutex stop_mutex;
  bool stopped = false;

  // The latest of each kind, for a client that connects late.
  mutable std::mutex mutex;
  mutable std::condition_variable report_ready;
  Message scene, cloud, surface, frame;
  std::vector<std::shared_ptr<Client>> clients;
  std::optional<std::string> test_report;

  std::atomic<std::uint64_t> dropped{0};
  std::atomic<std::uint64_t> ignored{0};
  std::atomic<std::uint64_t> rejected{0};
  std::atomic<std::uint64_t> refused{0};  ///< 403: no or a wrong token
  std::string token;                      ///< "" when none is asked
  std::atomic<std::uint64_t> published{0};
  std::atomic<std::uint64_t> total_clients{0};

  // Queues `event` for `c` (c->mutex held). Frames beyond the bound are dropped; a newer cloud or
  // surface replaces a queued one; a scene starts the queue afresh.
  void Enqueue(Client& c, Kind kind, const Message& event) {
    if (kind == Kind::kScene) {
      c.queue.clear();
    } else if (kind == Kind::kCloud || kind == Kind::kSurface) {
      std::erase_if(c.queue, [kind](const Client::Entry& e) { return e.kind == kind; });
    } else if (c.queue.size() >= options.client_queue) {
      dropped.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    c.queue.push_back({kind, event});
  }

  std::shared_ptr<Client> Connect() {
    auto c = std::make_shared<Client>();
    std::lock_guard lock(mutex);
    if (static_cast<int>(clients.size()) >= options.max_clients) return nullptr;
    {
      std::lock_guard client_lock(c->mutex);
      for (const Message* m : {&scene, &cloud, &surface, &frame}) {
        if (*m) c->queue.push_back({Kind::kOther, *m});
      }
    }
    clients.push_back(c);
    total_clients.fetch_add(1, std::memory_order_relaxed);
    return c;
  }

  void Disconnect(const std::shared_ptr<Client>& c) {
    std::lock_guard lock(mutex);
    std::erase(clients, c);
  }

  // The SSE stream of one client: waits for its queue, writes what is there. Returns false to end
  // the response (the client is gone or the server stops).
  bool Stream(Client& c, httplib::DataSink& sink) {
    std::vector<Message> batch;
    {
      std::unique_lock lock(c.mutex);
      c.ready.wait_for(lock, std::chrono::milliseconds(500),
                       [&] { return !c.queue.empty() || c.closed; });
      if (c.closed) return false;
      for (auto& e : c.queue) batch.push_back(std::move(e.event));
      c.queue.clear();
    }
    if (batch.empty()) {  // a comment line keeps the connection alive and detects a closed one
      static constexpr char kKeepAlive[] = ":\n\n";
      return sink.write(kKeepAlive, sizeof kKeepAlive - 1);
    }
    for (const Message& m : batch) {
      if (stopping.load()) return false;
      if (!sink.write(m->data(), m->size())) return false;
    }
    return true;
  }

  void HandleEvents(const httplib::Request&, httplib::Response& res) {
    std::shared_ptr<Client> c = Connect();
    if (!c) {
      res.status = 503;
      res.set_content("too many viewer clients\n", "text/plain");
      return;
    }
    res.set_header("Cache-Control", "no-cache");
    res.set_header("X-Accel-Buffering", "no");
    res.set_chunked_content_provider(
        "text/event-stream",
        [this, c](std::size_t, httplib::DataSink& sink) {
          if (stopping.load() || !Stream(*c, sink)) {
            sink.done();
            return false;
          }
          return true;
        },
        [this, c](bool) { Disconnect(c); });
  }

  void HandleMessage(const httplib::Request& req, httplib::Response& res) {
    // A client's message nested deeper than kMaxMessageDepth is refused: the parser is
    // iterative, but writing the kept report back (dump) recurses once per level, and a 1 MiB
    // body could nest 500 000 levels (a stack overflow on a server thread).
    constexpr int kMaxMessageDepth = 64;
    bool too_deep = false;
    const nlohmann::json::parser_callback_t depth_check =
        [&too_deep](int depth, nlohmann::json::parse_event_t, nlohmann::json&) {
          if (depth > kMaxMessageDepth) too_deep = true;
          return !too_deep;  // nothing of a refused message is kept
        };
    const nlohmann::json m =
        nlohmann::json::parse(req.body, depth_check, /*allow_exceptions=*/false);
    const bool known = !too_deep && m.is_object() && m.contains("type") && m["type"].is_string() &&
                       m["type"].get<std::string>() == "test_report";
    if (!known) {
      ignored.fetch_add(1, std::memory_order_relaxed);
      res.status = 400;
      res.set_content("ignored: not a known viewer message\n", "text/plain");
      return;
    }
    {
      std::lock_guard lock(mutex);
      test_report = m.dump();
    }
    report_ready.notify_all();
    res.status = 204;
  }

  // The constructor's steps: the server's sockets, threads and timeouts; the token check
  // (beyond loopback); the routes; bind and listen.
  void ConfigureServer();
  void RequireToken();
  void AddRoutes();
  void BindAndListen();

  static void Serve(httplib::Response& res, std::string_view body, const char* type) {
    res.set_header("Cache-Control", "no-cache");
    res.set_content(body.data(), body.size(), type);
  }
};

namespace {

void CheckOptions(const ViewerServerOptions& options) {
  if (options.port < 0 || options.port > 65535) {
    throw std::invalid_argument("ViewerServer: port " + std::to_string(options.port) +
                                " is not in 0..65535");
  }
  if (options.client_queue == 0) {
    throw std::invalid_argument("ViewerServer: client_queue must be at least 1");
  }
  if (options.max_clients < 1) {
    throw std::invalid_argument("ViewerServer: max_clients must be at least 1");
  }
  if (options.thread_nice < 0 || options.thread_nice > 19) {
    throw std::invalid_argument("ViewerServer: thread_nice must be in 0..19, is " +
                                std::to_string(options.thread_nice));
  }
}

}  // namespace

void ViewerServer::Impl::ConfigureServer() {
  httplib::Server& http = server;
  // SO_REUSEADDR only: httplib's default also sets SO_REUSEPORT, which lets a second server bind
  // a port that is in use.
  http.set_socket_options([](int sock) {
    int yes = 1;
    setsockopt(sock, SOL_SOCKET, SO_REUSEADDR, &yes, sizeof yes);
  });
  // Every SSE client holds a thread while connected; a few more serve the other requests.
  const int threads = options.max_clients + 4;
  const int nice = options.thread_nice;
  http.new_task_queue = [threads, nice] {
    return new NicePool(static_cast<std::size_t>(threads), nice);
  };
  // Short timeouts bound how long a stalled or idle connection keeps Stop() waiting.
  http.set_keep_alive_timeout(1);
  http.set_read_timeout(2, 0);
  http.set_write_timeout(2, 0);
  http.set_payload_max_length(1 << 20);
}

void ViewerServer::Impl::RequireToken() {
  // The token beyond loopback, checked before any route.
  token = !options.token.empty()             ? options.token
          : IsLoopback(options.bind_address) ? std::string()
                                             : RandomToken();
  if (token.empty()) return;
  server.set_pre_routing_handler([this](const httplib::Request& req, httplib::Response& res) {
    if (req.has_param("token") && SameToken(req.get_param_value("token"), token)) {
      res.set_header("Set-Cookie",
                     std::string(kCookie) + token + "; Path=/; HttpOnly; SameSite=Strict");
      return httplib::Server::HandlerResponse::Unhandled;
    }
    if (req.has_header("Cookie") && SameToken(CookieToken(req.get_header_value("Cookie")), token)) {
      return httplib::Server::HandlerResponse::Unhandled;
    }
    refused.fetch_add(1, std::memory_order_relaxed);
    res.status = 403;
    res.set_content("forbidden: this viewer needs its token (the URL it printed)\n", "text/plain");
    return httplib::Server::HandlerResponse::Handled;
  });
}

void ViewerServer::Impl::AddRoutes() {
  const std::string page = LivePage();
  const std::string_view three = ThreeJs();  // the library's own bytes: captured by value
  const std::string_view orbit = OrbitControlsJs();
  const std::string viewer_js(ViewerJs());
  httplib::Server& http = server;
  http.Get("/", [page](const httplib::Request&, httplib::Response& res) {
    Serve(res, page, "text/html; charset=utf-8");
  });
  http.Get("/index.html", [page](const httplib::Request&, httplib::Response& res) {
    Serve(res, page, "text/html; charset=utf-8");
  });
  http.Get("/viewer.js", [viewer_js](const httplib::Request&, httplib::Response& res) {
    Serve(res, viewer_js, "application/javascript");
  });
  http.Get("/three.min.js", [three](const httplib::Request&, httplib::Response& res) {
    Serve(res, three, "application/javascript");
  });
  http.Get("/OrbitControls.js", [orbit](const httplib::Request&, httplib::Response& res) {
    Serve(res, orbit, "application/javascript");
  });
  http.Get("/favicon.ico",
           [](const httplib::Request&, httplib::Response& res) { res.status = 204; });
  http.Get("/events",
           [this](const httplib::Request& req, httplib::Response& res) { HandleEvents(req, res); });
  http.Post("/message", [this](const httplib::Request& req, httplib::Response& res) {
    HandleMessage(req, res);
  });
  http.set_error_handler([this](const httplib::Request&, httplib::Response& res) {
    if (res.status >= 400 && res.status != 503) rejected.fetch_add(1);
  });
}

void ViewerServer::Impl::BindAndListen() {
  httplib::Server& http = server;
  const bool bound = options.port == 0 ? (port = http.bind_to_any_port(options.bind_address)) > 0
                                       : http.bind_to_port(options.bind_address, options.port);
  if (!bound) {
    throw std::runtime_error("ViewerServer: cannot listen on " + options.bind_address + ":" +
                             std::to_string(options.port) +
                             " (the port is in use, or the address is not one of this host's)");
  }
  if (options.port != 0) port = options.port;
  thread = std::thread([&http] { http.listen_after_bind(); });
  while (!http.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

ViewerServer::ViewerServer(ViewerServerOptions options) : impl_(std::make_unique<Impl>()) {
  CheckOptions(options);
  Impl& s = *impl_;
  s.options = options;
  s.ConfigureServer();
  s.RequireToken();
  s.AddRoutes();
  s.BindAndListen();
}

ViewerServer::~ViewerServer() { Stop(); }

void ViewerServer::Publish(std::string_view type, const std::string& json) {
  Impl& s = *impl_;
  if (s.stopping.load()) return;
  const Kind kind = KindOf(type);
  const Message event = MakeEvent(json);
  std::lock_guard lock(s.mutex);
  s.published.fetch_add(1, std::memory_order_relaxed);
  switch (kind) {
    case Kind::kScene:  // a new scene: what came before it belongs to the old one
      s.scene = event;
      s.cloud = s.surface = s.frame = nullptr;
      break;
    case Kind::kCloud:
      s.cloud = event;
      break;
    case Kind::kSurface:
      s.surface = event;
      break;
    case Kind::kFrame:
      s.frame = event;
      break;
    case Kind::kOther:
      break;
  }
  for (const auto& c : s.clients) {
    {
      std::lock_guard client_lock(c->mutex);
      s.Enqueue(*c, kind, event);
    }
    c->ready.notify_one();
  }
}

void ViewerServer::Stop() {
  Impl& s = *impl_;
  std::lock_guard stop_lock(s.stop_mutex);
  if (s.stopped) return;
  s.stopped = true;
  s.stopping = true;
  {
    std::lock_guard lock(s.mutex);
    for (const auto& c : s.clients) {
      {
        std::lock_guard client_lock(c->mutex);
        c->closed = true;
      }
      c->ready.notify_all();
    }
  }
  s.server.stop();
  if (s.thread.joinable()) s.thread.join();
}

int ViewerServer::port() const { return impl_->port; }
const std::string& ViewerServer::bind_address() const { return impl_->options.bind_address; }
std::string ViewerServer::url() const {
  // Bound to every interface: this host's browser reaches it on the loopback address.
  const std::string& a = impl_->options.bind_address;
  const std::string host = a == "0.0.0.0" || a == "::" ? "127.0.0.1" : a;
  std::string url = "http://" + host + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->token.empty()) url += "?token=" + impl_->token;
  return url;
}
bool ViewerServer::requires_token() const { return !impl_->token.empty(); }
const std::string& ViewerServer::token() const { return impl_->token; }
std::uint64_t ViewerServer::refused_requests() const { return impl_->refused.load(); }
std::uint64_t ViewerServer::dropped_frames() const { return impl_->dropped.load(); }
std::uint64_t ViewerServer::ignored_messages() const { return impl_->ignored.load(); }
std::uint64_t ViewerServer::rejected_requests() const { return impl_->rejected.load(); }
std::uint64_t ViewerServer::published() const { return impl_->published.load(); }
std::uint64_t ViewerServer::total_clients() const { return impl_->total_clients.load(); }
int ViewerServer::num_clients() const {
  std::lock_guard lock(impl_->mutex);
  return static_cast<int>(impl_->clients.size());
}

std::optional<std::string> ViewerServer::last_test_report() const {
  std::lock_guard lock(impl_->mutex);
  return impl_->test_report;
}

std::optional<std::string> ViewerServer::WaitForTestReport(double timeout_s) const {
  std::unique_lock lock(impl_->mutex);
  impl_->report_ready.wait_for(lock, std::chrono::duration<double>(timeout_s),
                               [&] { return impl_->test_report.has_value(); });
  return impl_->test_report;
}

}  // namespace dac::visualization
