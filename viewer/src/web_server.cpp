#include "mkp/viewer/web_server.hpp"

#include <fmt/format.h>

#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <condition_variable>
#include <deque>
#include <fstream>
#include <mutex>
#include <sstream>
#include <thread>
#include <unordered_map>

namespace mkp::viewer {

namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
namespace net = boost::asio;
using tcp = net::ip::tcp;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kMaxCommandsPending = 64;
constexpr std::size_t kMaxRequestBytes = std::size_t{16} * 1024;
constexpr std::size_t kMaxWsMessage = std::size_t{16} * 1024;

struct Message {
  std::shared_ptr<const std::string> data;
  bool binary = false;
  bool droppable = false;  // state frames only
};

/// One thread that runs page commands in order (control::send blocks up to a tick).
class CommandWorker {
 public:
  explicit CommandWorker(CommandHandler handler) : handler_(std::move(handler)) {}
  ~CommandWorker() { stop(); }
  void start() {
    thread_ = std::thread([this] { loop(); });
  }
  void stop() {
    {
      std::lock_guard lk(m_);
      stop_ = true;
    }
    cv_.notify_all();
    if (thread_.joinable()) thread_.join();
  }
  /// false when too many commands wait.
  bool submit(json request, std::function<void(json)> done) {
    {
      std::lock_guard lk(m_);
      if (stop_ || jobs_.size() >= kMaxCommandsPending) return false;
      jobs_.push_back({std::move(request), std::move(done)});
    }
    cv_.notify_one();
    return true;
  }

 private:
  // nlohmann::json's noexcept move runs its invariant assertion, which clang-tidy 14
  // counts as a possible throw.
  // NOLINTNEXTLINE(bugprone-exception-escape)
  struct Job {
    json request;
    std::function<void(json)> done;
  };
  void loop() {
    for (;;) {
      Job job;
      {
        std::unique_lock lk(m_);
        cv_.wait(lk, [&] { return stop_ || !jobs_.empty(); });
        if (stop_) return;
        job = std::move(jobs_.front());
        jobs_.pop_front();
      }
      json reply;
      try {
        reply = handler_(job.request);
      } catch (const std::exception& e) {
        reply = {{"type", "result"}, {"ok", false}, {"message", e.what()}};
      }
      job.done(std::move(reply));
    }
  }
  CommandHandler handler_;
  std::mutex m_;
  std::condition_variable cv_;
  std::deque<Job> jobs_;
  bool stop_ = false;
  std::thread thread_;
};

}  // namespace

class WsSession;

struct WebServer::Impl : std::enable_shared_from_this<WebServer::Impl> {
  ServerOptions options;
  OriginPolicy policy;
  HelloProvider hello;
  unsigned policy_port = 0;
  // Owned through pointers so that ~WebServer can destroy them (and every handler still queued,
  // which holds sessions, which hold this Impl) before the Impl itself.
  std::unique_ptr<net::io_context> ioc = std::make_unique<net::io_context>(1);
  std::unique_ptr<tcp::acceptor> acceptor = std::make_unique<tcp::acceptor>(*ioc);
  CommandWorker worker;
  std::thread io_thread;
  std::atomic<bool> started{false}, stopped{false};

  // Shared with the publishing threads.
  std::mutex m;
  std::shared_ptr<const std::string> latest_frame;
  std::shared_ptr<const std::string> scene;
  std::atomic<bool> frame_pending{false};

  // I/O thread only.
  std::unordered_map<std::uint64_t, std::weak_ptr<WsSession>> sessions;
  std::uint64_t next_session = 1;

  struct Counters {
    std::atomic<std::uint64_t> clients{0}, connections{0}, frames_published{0}, frames_sent{0},
        frames_dropped{0}, clients_dropped{0}, origin_refused{0}, host_refused{0}, not_found{0},
        commands{0};
  } counters;

  Impl(ServerOptions o, CommandHandler handler, HelloProvider h)
      : options(std::move(o)),
        policy(options.bind, options.port, options.allow_origins),
        hello(std::move(h)),
        worker(std::move(handler)) {}

  void listen();
  void doAccept();
  void deliverLatest();
  void broadcastMessage(const Message& msg);
  [[nodiscard]] ServerStats stats() const;
  [[nodiscard]] json statsJson() const;
};

// ------------------------------------------------------------------------------------------
// WebSocket session

class WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(tcp::socket&& socket, std::shared_ptr<WebServer::Impl> hub)
      : ws_(std::move(socket)), hub_(std::move(hub)) {}

  ~WsSession() {
    if (registered_) {
      hub_->sessions.erase(id_);
      --hub_->counters.clients;
    }
  }

  /// Takes the upgrade request: it is kept until the accept completes.
  void run(http::request<http::string_body>&& req) {
    upgrade_ = std::move(req);
    beast::get_lowest_layer(ws_).expires_never();
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator(
        [](websocket::response_type& res) { res.set(http::field::server, "mkp_viewer"); }));
    ws_.read_message_max(kMaxWsMessage);
    ws_.auto_fragment(false);
    boost::system::error_code ec;
    auto& sock = beast::get_lowest_layer(ws_).socket();
    sock.set_option(net::socket_base::send_buffer_size(hub_->options.send_buffer_bytes), ec);
    sock.set_option(tcp::no_delay(true), ec);
    try {
      peer_ = fmt::format("{}:{}", sock.remote_endpoint().address().to_string(),
                          sock.remote_endpoint().port());
    } catch (...) {
      peer_ = "?";
    }
    ws_.async_accept(upgrade_, beast::bind_front_handler(&WsSession::onAccept, shared_from_this()));
  }

  /// Queues a message; state frames beyond the bound replace the oldest unsent one.
  void push(const Message& msg) {
    if (closing_) return;
    if (writing_ && Clock::now() - write_started_ > hub_->options.slow_client_timeout) {
      dropClient();
      return;
    }
    if (msg.droppable) {
      std::size_t unsent = 0;
      for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i)
        unsent += queue_[i].droppable ? 1 : 0;
      if (unsent >= hub_->options.max_queue) {
        for (std::size_t i = writing_ ? 1 : 0; i < queue_.size(); ++i) {
          if (queue_[i].droppable) {
            queue_.erase(queue_.begin() + static_cast<std::ptrdiff_t>(i));
            ++hub_->counters.frames_dropped;
            break;
          }
        }
      }
    }
    queue_.push_back(msg);
    if (!writing_) writeNext();
  }

  void sendText(std::string text) {
    push({std::make_shared<const std::string>(std::move(text)), false, false});
  }

 private:
  void onAccept(beast::error_code ec) {
    if (ec) return;
    id_ = hub_->next_session++;
    hub_->sessions[id_] = weak_from_this();
    registered_ = true;
    ++hub_->counters.clients;
    ++hub_->counters.connections;
    // First the hello (session, path so far), then the scene, then the newest frame.
    if (hub_->hello) sendText(hub_->hello());
    std::shared_ptr<const std::string> scene, frame;
    {
      std::lock_guard lk(hub_->m);
      scene = hub_->scene;
      frame = hub_->latest_frame;
    }
    if (scene) push({scene, true, false});
    if (frame) push({frame, false, true});
    doRead();
  }

  void doRead() {
    ws_.async_read(buffer_, beast::bind_front_handler(&WsSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec) {
      closing_ = true;
      return;
    }
    std::string text = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    json request = json::parse(text, nullptr, false);
    if (request.is_discarded() || !request.is_object()) {
      sendText(
          json{{"type", "result"}, {"ok", false}, {"message", "bad request: not a JSON object"}}
              .dump());
    } else {
      std::weak_ptr<WsSession> weak = weak_from_this();
      auto* ioc = hub_->ioc.get();
      json id = request.value("id", json());
      const bool queued = hub_->worker.submit(std::move(request), [weak, ioc](json reply) {
        net::post(*ioc, [weak, reply = std::move(reply)]() mutable {
          if (auto self = weak.lock()) self->sendText(reply.dump());
        });
      });
      if (queued) {
        ++hub_->counters.commands;
      } else {
        sendText(json{{"type", "result"},
                      {"id", id},
                      {"ok", false},
                      {"message", "busy: too many commands pending"}}
                     .dump());
      }
    }
    doRead();
  }

  void writeNext() {
    if (queue_.empty() || closing_) return;
    writing_ = true;
    write_started_ = Clock::now();
    ws_.binary(queue_.front().binary);
    ws_.async_write(net::buffer(*queue_.front().data),
                    beast::bind_front_handler(&WsSession::onWrite, shared_from_this()));
  }

  void onWrite(beast::error_code ec, std::size_t) {
    writing_ = false;
    if (ec) {
      closing_ = true;
      queue_.clear();
      return;
    }
    if (queue_.front().droppable) ++hub_->counters.frames_sent;
    queue_.pop_front();
    writeNext();
  }

  void dropClient() {
    closing_ = true;
    ++hub_->counters.clients_dropped;
    fmt::print(stderr, "mkp_viewer: dropped client {}: a write stalled for more than {} ms\n",
               peer_, hub_->options.slow_client_timeout.count());
    boost::system::error_code ec;
    // Abrupt: a close handshake would itself wait behind the stalled write.
    beast::get_lowest_layer(ws_).socket().shutdown(tcp::socket::shutdown_both, ec);
    beast::get_lowest_layer(ws_).socket().close(ec);
  }

  websocket::stream<beast::tcp_stream> ws_;
  http::request<http::string_body> upgrade_;  // the upgrade request, until the accept completes
  std::shared_ptr<WebServer::Impl> hub_;
  beast::flat_buffer buffer_;
  std::deque<Message> queue_;
  bool writing_ = false, closing_ = false, registered_ = false;
  Clock::time_point write_started_;
  std::uint64_t id_ = 0;
  std::string peer_;
};

// ------------------------------------------------------------------------------------------
// HTTP session

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket&& socket, std::shared_ptr<WebServer::Impl> hub)
      : stream_(std::move(socket)), hub_(std::move(hub)) {}
  void run() { doRead(); }

 private:
  void doRead() {
    parser_.emplace();
    parser_->body_limit(kMaxRequestBytes);
    parser_->header_limit(kMaxRequestBytes);
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, *parser_,
                     beast::bind_front_handler(&HttpSession::onRead, shared_from_this()));
  }

  void onRead(beast::error_code ec, std::size_t) {
    if (ec) {
      if (ec != http::error::end_of_stream) {
        beast::error_code ignored;
        stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
      }
      return;
    }
    auto req = parser_->release();
    const std::string host(req[http::field::host]);
    if (!hub_->policy.hostAllowed(host)) {
      ++hub_->counters.host_refused;
      return respond(plain(req, http::status::forbidden, "forbidden host\n"), true);
    }
    if (websocket::is_upgrade(req)) {
      const std::string target(req.target());
      if (target != "/ws" && !target.starts_with("/ws?")) {
        ++hub_->counters.not_found;
        return respond(plain(req, http::status::not_found, "not found\n"), true);
      }
      std::optional<std::string_view> origin;
      const auto it = req.find(http::field::origin);
      if (it != req.end()) origin = std::string_view(it->value().data(), it->value().size());
      if (!hub_->policy.originAllowed(origin)) {
        ++hub_->counters.origin_refused;
        fmt::print(stderr, "mkp_viewer: refused a WebSocket from origin '{}'\n",
                   origin ? *origin : "");
        return respond(plain(req, http::status::forbidden, "forbidden origin\n"), true);
      }
      stream_.expires_never();
      std::make_shared<WsSession>(stream_.release_socket(), hub_)->run(std::move(req));
      return;
    }
    if (req.method() != http::verb::get && req.method() != http::verb::head) {
      auto res = plain(req, http::status::method_not_allowed, "method not allowed\n");
      res.set(http::field::allow, "GET, HEAD");
      return respond(std::move(res), true);
    }
    const std::string target(req.target());
    if (target == "/stats.json") {
      auto res = plain(req, http::status::ok, hub_->statsJson().dump() + "\n");
      res.set(http::field::content_type, "application/json");
      return respond(std::move(res), !req.keep_alive());
    }
    if (target ==
        "/favicon.ico") {  // browsers ask for it; an empty answer keeps their console clean
      auto res = plain(req, http::status::no_content, "");
      return respond(std::move(res), !req.keep_alive());
    }
    const auto file = hub_->options.files.lookup(target);
    if (!file) {
      ++hub_->counters.not_found;
      return respond(plain(req, http::status::not_found, "not found\n"), !req.keep_alive());
    }
    std::ifstream in(file->path, std::ios::binary);
    if (!in) {
      return respond(
          plain(req, http::status::internal_server_error,
                fmt::format("missing file {} (for the vendored three.js: npm ci in viewer)\n",
                            file->path.filename().string())),
          !req.keep_alive());
    }
    std::ostringstream body;
    body << in.rdbuf();
    auto res = plain(req, http::status::ok, body.str());
    res.set(http::field::content_type, file->content_type);
    return respond(std::move(res), !req.keep_alive());
  }

  static http::response<http::string_body> plain(const http::request<http::string_body>& req,
                                                 http::status status, std::string body) {
    http::response<http::string_body> res{status, req.version()};
    res.set(http::field::server, "mkp_viewer");
    res.set(http::field::content_type, "text/plain; charset=utf-8");
    res.set(http::field::cache_control, "no-cache");
    res.set("X-Content-Type-Options", "nosniff");
    res.set("X-Frame-Options", "DENY");
    res.set("Referrer-Policy", "no-referrer");
    res.keep_alive(req.keep_alive());
    const bool head = req.method() == http::verb::head;
    res.body() = std::move(body);
    res.prepare_payload();
    if (head) res.body().clear();
    return res;
  }

  void respond(http::response<http::string_body> res, bool close) {
    if (close) res.keep_alive(false);
    auto sp = std::make_shared<http::response<http::string_body>>(std::move(res));
    http::async_write(stream_, *sp,
                      [self = shared_from_this(), sp, close](beast::error_code ec, std::size_t) {
                        if (ec || close) {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                          return;
                        }
                        self->doRead();
                      });
  }

  beast::tcp_stream stream_;
  std::shared_ptr<WebServer::Impl> hub_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::string_body>> parser_;
};

// ------------------------------------------------------------------------------------------
// Hub

void WebServer::Impl::listen() {
  const std::string addr_text = options.bind == "localhost" ? "127.0.0.1" : options.bind;
  auto fail = [&](const std::string& why) {
    return std::runtime_error(
        fmt::format("cannot listen on {}:{}: {}", options.bind, options.port, why));
  };
  boost::system::error_code ec;
  const auto addr = net::ip::make_address(addr_text, ec);
  if (ec) throw fail("not an IP address");
  const tcp::endpoint ep(addr, static_cast<unsigned short>(options.port));
  acceptor->open(ep.protocol(), ec);
  if (ec) throw fail(ec.message());
  acceptor->set_option(net::socket_base::reuse_address(true), ec);
  acceptor->bind(ep, ec);
  if (ec) throw fail(ec.message());
  acceptor->listen(net::socket_base::max_listen_connections, ec);
  if (ec) throw fail(ec.message());
  policy_port = acceptor->local_endpoint().port();
  policy.setPort(policy_port);
}

void WebServer::Impl::doAccept() {
  acceptor->async_accept(*ioc,
                         [self = shared_from_this()](beast::error_code ec, tcp::socket socket) {
                           if (!ec) std::make_shared<HttpSession>(std::move(socket), self)->run();
                           if (self->acceptor->is_open()) self->doAccept();
                         });
}

void WebServer::Impl::deliverLatest() {
  frame_pending = false;
  std::shared_ptr<const std::string> frame;
  {
    std::lock_guard lk(m);
    frame = latest_frame;
  }
  if (frame) broadcastMessage({frame, false, true});
}

void WebServer::Impl::broadcastMessage(const Message& msg) {
  std::vector<std::shared_ptr<WsSession>> live;
  for (auto it = sessions.begin(); it != sessions.end();) {
    if (auto s = it->second.lock()) {
      live.push_back(std::move(s));
      ++it;
    } else {
      it = sessions.erase(it);
    }
  }
  for (auto& s : live) s->push(msg);
}

WebServer::WebServer(ServerOptions options, CommandHandler handler, HelloProvider hello)
    : impl_(std::make_shared<Impl>(std::move(options), std::move(handler), std::move(hello))) {
  impl_->listen();
}

WebServer::~WebServer() {
  stop();
  // Destroying the io_context destroys the handlers it still holds, hence the sessions.
  impl_->acceptor.reset();
  impl_->ioc.reset();
  impl_->sessions.clear();
}

unsigned WebServer::port() const { return impl_->policy_port; }

void WebServer::start() {
  if (impl_->started.exchange(true)) return;
  impl_->worker.start();
  impl_->doAccept();
  impl_->io_thread = std::thread([impl = impl_.get()] { impl->ioc->run(); });
}

void WebServer::stop() {
  if (impl_->stopped.exchange(true)) return;
  impl_->ioc->stop();
  if (impl_->io_thread.joinable()) impl_->io_thread.join();
  impl_->worker.stop();
}

void WebServer::publishState(std::string frame_json) {
  ++impl_->counters.frames_published;
  {
    std::lock_guard lk(impl_->m);
    impl_->latest_frame = std::make_shared<const std::string>(std::move(frame_json));
  }
  if (!impl_->frame_pending.exchange(true)) {
    net::post(*impl_->ioc, [impl = impl_.get()] { impl->deliverLatest(); });
  }
}

void WebServer::publishScene(std::string scene_bin) {
  auto scene = std::make_shared<const std::string>(std::move(scene_bin));
  {
    std::lock_guard lk(impl_->m);
    impl_->scene = scene;
    impl_->latest_frame.reset();
  }
  net::post(*impl_->ioc, [impl = impl_.get(), scene] {
    if (impl->hello)
      impl->broadcastMessage({std::make_shared<const std::string>(impl->hello()), false, false});
    impl->broadcastMessage({scene, true, false});
  });
}

void WebServer::broadcast(std::string text) {
  auto msg = std::make_shared<const std::string>(std::move(text));
  net::post(*impl_->ioc, [impl = impl_.get(), msg] {
    impl->broadcastMessage({msg, false, false});
  });
}

ServerStats WebServer::stats() const { return impl_->stats(); }

ServerStats WebServer::Impl::stats() const {
  const auto& c = counters;
  ServerStats s;
  s.clients = c.clients;
  s.connections = c.connections;
  s.frames_published = c.frames_published;
  s.frames_sent = c.frames_sent;
  s.frames_dropped = c.frames_dropped;
  s.clients_dropped = c.clients_dropped;
  s.origin_refused = c.origin_refused;
  s.host_refused = c.host_refused;
  s.not_found = c.not_found;
  s.commands = c.commands;
  return s;
}

json WebServer::statsJson() const { return impl_->statsJson(); }

json WebServer::Impl::statsJson() const {
  const ServerStats s = stats();
  return {{"clients", s.clients},
          {"connections", s.connections},
          {"frames_published", s.frames_published},
          {"frames_sent", s.frames_sent},
          {"frames_dropped", s.frames_dropped},
          {"clients_dropped", s.clients_dropped},
          {"origin_refused", s.origin_refused},
          {"host_refused", s.host_refused},
          {"not_found", s.not_found},
          {"commands", s.commands}};
}

}  // namespace mkp::viewer
