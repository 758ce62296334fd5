#include "swarm_view/server.hpp"

#include <algorithm>
#include <array>
#include <fstream>
#include <future>
#include <list>
#include <mutex>
#include <sstream>
#include <stdexcept>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <nlohmann/json.hpp>

namespace swarm_view {

namespace net = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = net::ip::tcp;

namespace {
constexpr std::size_t kMaxClientMessage = 1 << 20;  // a client frame larger than this closes it
constexpr int kMaxChannels = 16;
constexpr std::size_t kMaxLatencySamples = 1000000;
std::int64_t wallNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}
}  // namespace

struct Server::Impl {
  // Declaration order matters: the io_context is destroyed before the counters, and its
  // pending handlers hold the sessions, whose destructors update the counters.
  ServerOptions opts;
  std::vector<Channel> channels;
  std::string session_id;
  std::array<std::atomic<int>, kMaxChannels> subscribers{};
  std::atomic<int> clients{0};
  int next_client = 1;  // I/O thread only
  std::atomic<std::uint64_t> dropped_closed{0}, errors_closed{0};
  class WsSession;
  std::list<std::weak_ptr<WsSession>> sessions;  // I/O thread only
  std::vector<double> latency_ms;                // I/O thread only; the first kMaxLatencySamples
  net::io_context ioc{1};
  tcp::acceptor ws_acceptor{ioc};
  tcp::acceptor http_acceptor{ioc};
  std::thread thread;

  int slot(std::uint32_t channel_id) const {
    for (std::size_t i = 0; i < channels.size(); ++i)
      if (channels[i].id == channel_id) return static_cast<int>(i);
    return -1;
  }

  void acceptWs();
  void acceptHttp();
};

// One WebSocket client. All members are touched on the I/O thread only.
class Server::Impl::WsSession : public std::enable_shared_from_this<WsSession> {
 public:
  WsSession(Impl& server, tcp::socket socket)
      : server_(server),
        ws_(std::move(socket)),
        proto_(server.channels, server.opts.queue_frames, server.opts.parameters) {}

  ~WsSession() {
    for (const auto& c : server_.channels) {
      if (proto_.subscribed(c.id))
        server_.subscribers[static_cast<std::size_t>(server_.slot(c.id))]--;
    }
    server_.dropped_closed += proto_.queue().dropped();
    server_.errors_closed += proto_.errors();
    server_.clients--;
  }

  void start() {
    server_.clients++;
    // Read the upgrade request first: the client must offer our subprotocol.
    http::async_read(
        ws_.next_layer(), buffer_, request_,
        [self = shared_from_this()](beast::error_code ec, std::size_t) { self->onRequest(ec); });
  }

  void publish(std::uint32_t channel_id, std::uint64_t ts, const std::string& payload,
               std::int64_t origin_ns) {
    if (!open_) return;
    proto_.publish(channel_id, ts, payload, origin_ns);
    flush();
  }
  void time(std::uint64_t ts) {
    if (!open_) return;
    proto_.time(ts);
    flush();
  }
  std::uint64_t dropped() const { return proto_.queue().dropped(); }
  std::uint64_t errors() const { return proto_.errors(); }

 private:
  void onRequest(beast::error_code ec) {
    if (ec) return;
    if (!websocket::is_upgrade(request_)) return reject("swarm_view: WebSocket endpoint\n");
    const std::string offered(request_[http::field::sec_websocket_protocol]);
    if (offered.find(kSubprotocol) == std::string::npos)
      return reject(std::string("swarm_view: subprotocol ") + kSubprotocol + " required\n");
    beast::get_lowest_layer(ws_).expires_never();  // the websocket stream's own timeouts apply
    // Server defaults: 300 s idle timeout with keep-alive pings, so a client that only listens
    // (Foxglove, the page) answers the pings and stays, and one that stopped reading is dropped.
    ws_.set_option(websocket::stream_base::timeout::suggested(beast::role_type::server));
    ws_.set_option(websocket::stream_base::decorator([](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, kSubprotocol);
      res.set(http::field::server, "swarm_view");
    }));
    ws_.read_message_max(kMaxClientMessage);
    ws_.async_accept(request_,
                     [self = shared_from_this()](beast::error_code e) { self->onAccept(e); });
  }

  void reject(const std::string& why) {
    auto res = std::make_shared<http::response<http::string_body>>(http::status::bad_request,
                                                                   request_.version());
    res->set(http::field::content_type, "text/plain");
    res->body() = why;
    res->prepare_payload();
    res->keep_alive(false);
    http::async_write(
        ws_.next_layer(), *res, [self = shared_from_this(), res](beast::error_code, std::size_t) {
          beast::error_code ignored;
          self->ws_.next_layer().socket().shutdown(tcp::socket::shutdown_send, ignored);
        });
  }

  void log(const std::string& what) const {
    if (server_.opts.log) server_.opts.log("client " + std::to_string(number_) + " " + what);
  }

  void onAccept(beast::error_code ec) {
    if (ec) return;
    open_ = true;
    number_ = server_.next_client++;
    log("connected from " +
        beast::get_lowest_layer(ws_).socket().remote_endpoint(ec).address().to_string());
    proto_.open(server_.opts.name, server_.session_id, server_.opts.capabilities);
    flush();
    read();
  }

  void read() {
    ws_.async_read(buffer_, [self = shared_from_this()](beast::error_code ec, std::size_t) {
      self->onRead(ec);
    });
  }

  void onRead(beast::error_code ec) {
    if (ec) {
      if (open_) log("disconnected (" + ec.message() + ")");
      open_ = false;
      return;
    }
    const std::string data = beast::buffers_to_string(buffer_.data());
    buffer_.consume(buffer_.size());
    std::array<bool, kMaxChannels> before{};
    for (std::size_t i = 0; i < server_.channels.size(); ++i)
      before[i] = proto_.subscribed(server_.channels[i].id);
    if (ws_.got_text()) {
      proto_.onText(data);
    } else {
      proto_.onBinary(data.size());
    }
    for (std::size_t i = 0; i < server_.channels.size(); ++i) {
      const bool now = proto_.subscribed(server_.channels[i].id);
      if (now == before[i]) continue;
      server_.subscribers[i] += now ? 1 : -1;
      log(std::string(now ? "subscribed to " : "unsubscribed from ") + server_.channels[i].topic);
    }
    flush();
    read();
  }

  void flush() {
    if (writing_ || !open_) return;
    if (!proto_.queue().pop(current_)) return;
    writing_ = true;
    ws_.binary(current_.binary);
    ws_.async_write(
        net::buffer(current_.data), [self = shared_from_this()](beast::error_code ec, std::size_t) {
          self->writing_ = false;
          if (ec) {
            self->open_ = false;
            return;
          }
          auto& lat = self->server_.latency_ms;
          if (self->current_.origin_ns > 0 && lat.size() < kMaxLatencySamples)
            lat.push_back(1e-6 * static_cast<double>(wallNs() - self->current_.origin_ns));
          self->flush();
        });
  }

  Impl& server_;
  websocket::stream<beast::tcp_stream> ws_;
  ClientProtocol proto_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  Outgoing current_;  // the frame being written (out of the queue, so never dropped mid-write)
  bool writing_ = false;
  bool open_ = false;
  int number_ = 0;
};

namespace {

// The web page: a fixed set of files, nothing else is served.
struct Route {
  const char* target;
  const char* file;  // relative to the web folder
  const char* type;
};
constexpr Route kRoutes[] = {
    {"/", "index.html", "text/html; charset=utf-8"},
    {"/index.html", "index.html", "text/html; charset=utf-8"},
    {"/app.js", "app.js", "text/javascript; charset=utf-8"},
    {"/three.module.js", "node_modules/three/build/three.module.js",
     "text/javascript; charset=utf-8"},
    {"/three.core.js", "node_modules/three/build/three.core.js", "text/javascript; charset=utf-8"},
    {"/addons/controls/OrbitControls.js",
     "node_modules/three/examples/jsm/controls/OrbitControls.js", "text/javascript; charset=utf-8"},
};

class HttpSession : public std::enable_shared_from_this<HttpSession> {
 public:
  HttpSession(tcp::socket socket, const ServerOptions& opts, std::uint16_t ws_port)
      : stream_(std::move(socket)), opts_(opts), ws_port_(ws_port) {}
  void start() { read(); }

 private:
  void read() {
    request_ = {};
    stream_.expires_after(std::chrono::seconds(30));
    http::async_read(stream_, buffer_, request_,
                     [self = shared_from_this()](beast::error_code ec, std::size_t) {
                       if (!ec) self->respond();
                     });
  }

  void respond() {
    auto res =
        std::make_shared<http::response<http::string_body>>(http::status::ok, request_.version());
    res->set(http::field::server, "swarm_view");
    res->set(http::field::cache_control, "no-cache");
    res->keep_alive(request_.keep_alive());
    const std::string target(request_.target().substr(0, request_.target().find('?')));
    if (request_.method() != http::verb::get && request_.method() != http::verb::head) {
      res->result(http::status::method_not_allowed);
      res->set(http::field::content_type, "text/plain");
      res->body() = "GET only\n";
    } else if (target == "/config.json") {
      res->set(http::field::content_type, "application/json");
      res->body() = nlohmann::json{{"wsPort", ws_port_}}.dump();
    } else {
      const Route* route = nullptr;
      for (const auto& r : kRoutes)
        if (target == r.target) route = &r;
      std::ifstream f;
      if (route != nullptr) f.open(opts_.web_dir + "/" + route->file, std::ios::binary);
      if (!f.is_open() || !f) {
        res->result(http::status::not_found);
        res->set(http::field::content_type, "text/plain");
        res->body() = route ? std::string("not installed: ") + route->file + " (run tools/setup)\n"
                            : "not found\n";
      } else {
        std::ostringstream body;
        body << f.rdbuf();
        res->set(http::field::content_type, route->type);
        res->body() = body.str();
      }
    }
    res->prepare_payload();
    if (request_.method() == http::verb::head) res->body().clear();
    http::async_write(stream_, *res,
                      [self = shared_from_this(), res](beast::error_code ec, std::size_t) {
                        if (ec) return;
                        if (res->keep_alive()) {
                          self->read();
                        } else {
                          beast::error_code ignored;
                          self->stream_.socket().shutdown(tcp::socket::shutdown_send, ignored);
                        }
                      });
  }

  beast::tcp_stream stream_;
  const ServerOptions& opts_;
  std::uint16_t ws_port_;
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
};

void listen(tcp::acceptor& acc, const std::string& bind, std::uint16_t port, const char* what) {
  beast::error_code ec;
  const auto addr = net::ip::make_address(bind, ec);
  if (ec) throw std::runtime_error("bad --bind address '" + bind + "'");
  const tcp::endpoint ep(addr, port);
  acc.open(ep.protocol(), ec);
  if (!ec) acc.set_option(net::socket_base::reuse_address(true), ec);
  if (!ec) acc.bind(ep, ec);
  if (!ec) acc.listen(net::socket_base::max_listen_connections, ec);
  if (ec) {
    throw std::runtime_error(std::string("cannot listen for ") + what + " on " + bind + ":" +
                             std::to_string(port) + ": " + ec.message());
  }
}

}  // namespace

void Server::Impl::acceptWs() {
  ws_acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
    if (ec) return;  // acceptor closed
    auto session = std::make_shared<WsSession>(*this, std::move(s));
    sessions.remove_if([](const std::weak_ptr<WsSession>& w) { return w.expired(); });
    sessions.push_back(session);
    session->start();
    acceptWs();
  });
}

void Server::Impl::acceptHttp() {
  http_acceptor.async_accept(net::make_strand(ioc), [this](beast::error_code ec, tcp::socket s) {
    if (ec) return;
    std::make_shared<HttpSession>(std::move(s), opts, ws_acceptor.local_endpoint().port())->start();
    acceptHttp();
  });
}

Server::Server(ServerOptions options, std::vector<Channel> channels) : impl_(new Impl) {
  if (channels.size() > kMaxChannels) throw std::runtime_error("too many channels");
  impl_->opts = std::move(options);
  impl_->channels = std::move(channels);
  impl_->session_id = std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                         std::chrono::system_clock::now().time_since_epoch())
                                         .count());
}

Server::~Server() {
  stop();
}

void Server::start() {
  listen(impl_->ws_acceptor, impl_->opts.bind, impl_->opts.ws_port, "WebSocket");
  if (impl_->opts.http_port != 0) {
    listen(impl_->http_acceptor, impl_->opts.bind, impl_->opts.http_port, "the web page");
    impl_->acceptHttp();
  }
  impl_->acceptWs();
  impl_->thread = std::thread([this] { impl_->ioc.run(); });
}

void Server::stop() {
  if (!impl_->thread.joinable()) return;
  impl_->ioc.stop();
  impl_->thread.join();
}

std::uint16_t Server::wsPort() const {
  return impl_->ws_acceptor.local_endpoint().port();
}
std::uint16_t Server::httpPort() const {
  return impl_->http_acceptor.is_open() ? impl_->http_acceptor.local_endpoint().port() : 0;
}

bool Server::wanted(std::uint32_t channel_id) const {
  const int i = impl_->slot(channel_id);
  return i >= 0 && impl_->subscribers[static_cast<std::size_t>(i)].load() > 0;
}

int Server::subscribers(std::uint32_t channel_id) const {
  const int i = impl_->slot(channel_id);
  return i >= 0 ? impl_->subscribers[static_cast<std::size_t>(i)].load() : 0;
}

void Server::publish(std::uint32_t channel_id, std::uint64_t timestamp_ns,
                     std::shared_ptr<const std::string> payload, std::int64_t origin_ns) {
  net::post(impl_->ioc, [impl = impl_.get(), channel_id, timestamp_ns, payload, origin_ns] {
    for (auto& w : impl->sessions)
      if (auto s = w.lock()) s->publish(channel_id, timestamp_ns, *payload, origin_ns);
  });
}

void Server::broadcastTime(std::uint64_t timestamp_ns) {
  net::post(impl_->ioc, [impl = impl_.get(), timestamp_ns] {
    for (auto& w : impl->sessions)
      if (auto s = w.lock()) s->time(timestamp_ns);
  });
}

LatencySummary Server::latency() const {
  // Read on the I/O thread while it runs; after stop() the thread is gone and it is ours.
  std::vector<double> v;
  if (impl_->thread.joinable()) {
    auto p = std::make_shared<std::promise<std::vector<double>>>();
    auto f = p->get_future();
    net::post(impl_->ioc, [impl = impl_.get(), p] { p->set_value(impl->latency_ms); });
    if (f.wait_for(std::chrono::seconds(2)) != std::future_status::ready) return {};
    v = f.get();
  } else {
    v = impl_->latency_ms;
  }
  LatencySummary out;
  out.frames = v.size();
  if (v.empty()) return out;
  std::sort(v.begin(), v.end());
  const auto at = [&](double q) {
    return v[std::min(v.size() - 1,
                      static_cast<std::size_t>(q * static_cast<double>(v.size() - 1) + 0.5))];
  };
  out.median_ms = at(0.5);
  out.p99_ms = at(0.99);
  out.max_ms = v.back();
  return out;
}

ServerStats Server::stats() const {
  ServerStats st;
  st.clients = impl_->clients.load();
  auto live = std::make_shared<std::promise<std::pair<std::uint64_t, std::uint64_t>>>();
  auto f = live->get_future();
  net::post(impl_->ioc, [impl = impl_.get(), live] {
    std::uint64_t d = 0, e = 0;
    for (auto& w : impl->sessions)
      if (auto s = w.lock()) d += s->dropped(), e += s->errors();
    live->set_value({d, e});
  });
  if (f.wait_for(std::chrono::seconds(2)) == std::future_status::ready) {
    const auto [d, e] = f.get();
    st.dropped = d;
    st.errors = e;
  }
  st.dropped += impl_->dropped_closed.load();
  st.errors += impl_->errors_closed.load();
  return st;
}

}  // namespace swarm_view
