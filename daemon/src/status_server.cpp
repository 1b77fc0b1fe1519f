#include "motl/daemon/status_server.hpp"
#include "motl/drivers/thread_name.hpp"

#include <algorithm>
#include <array>
#include <atomic>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>
#include <utility>

#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <spdlog/spdlog.h>

#include "motl/daemon/http_request.hpp"
#include "motl/daemon/live_view.hpp"

namespace motl::daemon {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::ip::tcp;

constexpr auto kFirstAcceptBackoff = std::chrono::milliseconds(10);
constexpr auto kLastAcceptBackoff = std::chrono::milliseconds(1000);

http::response<http::string_body> make_response(http::status status, std::string content_type, std::string body) {
  http::response<http::string_body> r{status, 11};
  r.set(http::field::content_type, std::move(content_type));
  r.set(http::field::cache_control, "no-store");
  r.keep_alive(false);  // Connection: close
  r.body() = std::move(body);
  r.prepare_payload();
  return r;
}

http::response<http::string_body> error_response(http::status status) {
  const std::string reason(http::obsolete_reason(status));
  return make_response(status, "application/json", "{\"error\":\"" + reason + "\"}\n");
}

}  // namespace

class StreamSession;

struct StatusServer::Impl {
  // Declared before `io`: sessions still queued in it when it is destroyed count themselves out.
  StatusServerOptions options;
  Handler handler;
  Endpoints endpoints;
  // io thread only:
  std::size_t live = 0;
  std::chrono::milliseconds accept_backoff{0};
  // any thread:
  std::atomic<std::uint64_t> requests{0}, refused{0}, accept_errors{0}, timed_out{0};
  std::atomic<std::size_t> connections{0};
  // /live viewers (io thread only), and their counters (any thread).
  std::set<std::shared_ptr<StreamSession>> streams;
  std::atomic<std::uint64_t> viewers_total{0}, viewers_cut{0}, frames_offered{0}, frames_sent{0}, frames_dropped{0},
      frames_superseded{0};
  std::atomic<std::size_t> viewers{0};
  // The newest published frame, and whether a broadcast of it is queued: at most one is, so a
  // server thread that falls behind holds one frame, not a backlog.
  std::mutex latest_mutex;
  std::shared_ptr<const ViewFrame> latest;
  bool broadcast_queued = false;  // guarded by latest_mutex
  asio::io_context io;
  tcp::acceptor acceptor{io};
  asio::steady_timer accept_timer{io};
  std::thread thread;
  std::uint16_t port = 0;

  // A session opens (+1) or closes (-1): the count the cap and /status read. io thread only.
  void count_connection(int delta) {
    live = delta > 0 ? live + 1 : live - 1;
    connections.store(live, std::memory_order_relaxed);
  }
  void accept();
  void broadcast(const std::shared_ptr<const ViewFrame>& frame);
  void add_stream(const std::shared_ptr<StreamSession>& stream);
  void remove_stream(const std::shared_ptr<StreamSession>& stream);
  void on_accept_error(const boost::system::error_code& ec);
  void refuse(tcp::socket socket);
};

// A /live viewer: the response head, then one event per frame. At most one frame is being
// written and one waits; a newer frame replaces the waiting one. The socket is also read, so a
// viewer that goes away is noticed even while no frame is published.
class StreamSession : public std::enable_shared_from_this<StreamSession> {
 public:
  StreamSession(tcp::socket socket, StatusServer::Impl& server)
      : socket_(std::move(socket)), deadline_(socket_.get_executor()), server_(server) {
    server_.count_connection(+1);
  }
  ~StreamSession() {
    server_.count_connection(-1);
  }

  void start() {
    server_.add_stream(shared_from_this());
    auto head = std::make_shared<const std::string>(
        "HTTP/1.1 200 OK\r\nContent-Type: text/event-stream\r\nCache-Control: no-store\r\n"
        "X-Accel-Buffering: no\r\nConnection: close\r\n\r\nretry: 2000\n\n");
    write(std::move(head), false);
    read();
  }

  void offer(std::shared_ptr<const std::string> event) {
    if (closed_) return;
    server_.frames_offered.fetch_add(1, std::memory_order_relaxed);
    if (!writing_) return write(std::move(event), true);
    if (waiting_) server_.frames_dropped.fetch_add(1, std::memory_order_relaxed);
    waiting_ = std::move(event);
  }

  void close() {
    if (closed_) return;
    closed_ = true;
    boost::system::error_code ignored;
    deadline_.cancel();
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
    server_.remove_stream(shared_from_this());
  }

 private:
  void write(std::shared_ptr<const std::string> bytes, bool frame) {
    writing_ = true;
    const std::uint64_t write = ++writes_;
    // The deadline of this write: a viewer that does not take it in time is cut.
    deadline_.expires_after(server_.options.stream_write_timeout);
    deadline_.async_wait([self = shared_from_this(), write](const boost::system::error_code& ec) {
      if (ec || self->closed_ || !self->writing_ || self->writes_ != write) return;
      self->server_.viewers_cut.fetch_add(1, std::memory_order_relaxed);
      self->close();
    });
    const asio::const_buffer buffer(bytes->data(), bytes->size());
    asio::async_write(socket_, buffer,
                      [self = shared_from_this(), bytes = std::move(bytes), frame](const boost::system::error_code& ec,
                                                                                   std::size_t) {
                        self->on_written(ec, frame);
                      });
  }

  void on_written(const boost::system::error_code& ec, bool frame) {
    writing_ = false;
    if (ec || closed_) return close();
    if (frame) server_.frames_sent.fetch_add(1, std::memory_order_relaxed);
    if (waiting_) return write(std::move(waiting_), true);
    deadline_.cancel();
  }

  // A viewer sends nothing after its request; end of stream or an error means it is gone.
  void read() {
    socket_.async_read_some(asio::buffer(scratch_), [self = shared_from_this()](const boost::system::error_code& ec,
                                                                               std::size_t) {
      if (ec) return self->close();
      self->read();
    });
  }

  tcp::socket socket_;
  asio::steady_timer deadline_;
  StatusServer::Impl& server_;
  std::shared_ptr<const std::string> waiting_;
  std::array<char, 512> scratch_{};
  std::uint64_t writes_ = 0;
  bool writing_ = false;
  bool closed_ = false;
};

void StatusServer::Impl::add_stream(const std::shared_ptr<StreamSession>& stream) {
  streams.insert(stream);
  viewers_total.fetch_add(1, std::memory_order_relaxed);
  viewers.store(streams.size(), std::memory_order_relaxed);
  if (options.feed != nullptr) options.feed->set_viewers(streams.size());
}

void StatusServer::Impl::remove_stream(const std::shared_ptr<StreamSession>& stream) {
  streams.erase(stream);
  viewers.store(streams.size(), std::memory_order_relaxed);
  if (options.feed != nullptr) options.feed->set_viewers(streams.size());
}

// Once per frame, whatever the number of viewers: one serialisation, shared by every buffer.
void StatusServer::Impl::broadcast(const std::shared_ptr<const ViewFrame>& frame) {
  if (streams.empty()) return;
  auto event = std::make_shared<const std::string>("data: " + view_frame_json(*frame) + "\n\n");
  const std::vector<std::shared_ptr<StreamSession>> now(streams.begin(), streams.end());  // offer may close
  for (const auto& stream : now) stream->offer(event);
}

namespace {

// One client: read the request head (bounded size, one deadline for the whole exchange), answer,
// close. A slow or silent client (slowloris) is closed at its deadline whatever it sends.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, StatusServer::Impl& server) : stream_(std::move(socket)), server_(server) {
    server_.count_connection(+1);
  }
  ~Session() {
    server_.count_connection(-1);
  }

  void run() {
    parser_.header_limit(static_cast<std::uint32_t>(kMaxRequestHeaderBytes));
    stream_.expires_after(server_.options.client_timeout);
    http::async_read_header(stream_, buffer_, parser_,
                            [self = shared_from_this()](const beast::error_code& ec, std::size_t) { self->on_head(ec); });
  }

 private:
  void on_head(const beast::error_code& ec) {
    if (ec == beast::error::timeout) {
      server_.timed_out.fetch_add(1, std::memory_order_relaxed);
      return close();
    }
    if (ec == http::error::end_of_stream || ec == asio::error::eof || ec == asio::error::connection_reset)
      return close();
    if (ec == http::error::header_limit) return answer(error_response(http::status::request_header_fields_too_large));
    if (ec) return answer(error_response(http::status::bad_request));
    const auto& request = parser_.get();
    const std::string_view target(request.target().data(), request.target().size());
    const StatusServer::Endpoint* endpoint = nullptr;
    switch (route_target(std::string_view(request.method_string().data(), request.method_string().size()), target)) {
      case HttpRoute::kStatus:
        break;
      case HttpRoute::kMethodNotAllowed: {
        auto r = error_response(http::status::method_not_allowed);
        r.set(http::field::allow, "GET");
        return answer(std::move(r));
      }
      case HttpRoute::kNotFound: {
        // A GET of a path other than /status: the live stream, or one of the other endpoints.
        const std::string path(target.substr(0, target.find('?')));
        if (path == "/live" && server_.options.feed != nullptr) return stream();
        const auto found = server_.endpoints.find(path);
        if (found == server_.endpoints.end()) return answer(error_response(http::status::not_found));
        endpoint = &found->second;
        break;
      }
      default:
        return answer(error_response(http::status::bad_request));
    }
    try {
      if (endpoint == nullptr) return answer(make_response(http::status::ok, "application/json", server_.handler()));
      const std::size_t q = target.find('?');
      const std::string_view query = q == std::string_view::npos ? std::string_view() : target.substr(q + 1);
      answer(make_response(http::status::ok, endpoint->content_type,
                           endpoint->query_handler ? endpoint->query_handler(query) : endpoint->handler()));
    } catch (const std::out_of_range&) {
      answer(error_response(http::status::not_found));
    } catch (const std::exception&) {
      answer(error_response(http::status::internal_server_error));
    }
  }

  void stream() {
    if (server_.streams.size() >= server_.options.max_viewers) {
      auto r = error_response(http::status::service_unavailable);
      r.set(http::field::retry_after, "5");
      return answer(std::move(r));
    }
    server_.requests.fetch_add(1, std::memory_order_relaxed);
    stream_.expires_never();
    std::make_shared<StreamSession>(stream_.release_socket(), server_)->start();
  }

  void answer(http::response<http::string_body> response) {
    server_.requests.fetch_add(1, std::memory_order_relaxed);
    response_ = std::move(response);
    http::async_write(stream_, response_,
                      [self = shared_from_this()](const beast::error_code&, std::size_t) { self->close(); });
  }

  void close() {
    beast::error_code ignored;
    stream_.socket().shutdown(tcp::socket::shutdown_both, ignored);
    stream_.close();
  }

  beast::tcp_stream stream_;
  beast::flat_buffer buffer_;
  http::request_parser<http::empty_body> parser_;
  http::response<http::string_body> response_;
  StatusServer::Impl& server_;
};

}  // namespace

// More clients than max_connections: answered 503 at once and closed, so idle connections can
// neither exhaust the process's file descriptors (the state files need some) nor lock out the
// operator for longer than their deadline.
void StatusServer::Impl::refuse(tcp::socket socket) {
  refused.fetch_add(1, std::memory_order_relaxed);
  static const std::string kBusy =
      "HTTP/1.1 503 Service Unavailable\r\nContent-Type: application/json\r\nContent-Length: 34\r\n"
      "Retry-After: 1\r\nConnection: close\r\n\r\n{\"error\":\"Service Unavailable\"}\n\n\n";
  boost::system::error_code ignored;
  socket.non_blocking(true, ignored);
  socket.write_some(asio::buffer(kBusy), ignored);  // a fresh socket's buffer takes it; else drop
  socket.shutdown(tcp::socket::shutdown_both, ignored);
  socket.close(ignored);
}

void StatusServer::Impl::on_accept_error(const boost::system::error_code& ec) {
  accept_errors.fetch_add(1, std::memory_order_relaxed);
  // EMFILE, ENFILE, ENOBUFS...: retrying at once would spin. Wait, growing, then try again.
  const bool first = accept_backoff.count() == 0;
  accept_backoff = first ? kFirstAcceptBackoff : std::min(2 * accept_backoff, kLastAcceptBackoff);
  if (first) spdlog::warn("status: accept failed ({}); retrying with back-off up to 1 s", ec.message());
  accept_timer.expires_after(accept_backoff);
  accept_timer.async_wait([this](const boost::system::error_code& wait) {
    if (!wait && acceptor.is_open()) accept();
  });
}

void StatusServer::Impl::accept() {
  acceptor.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
    if (ec) return on_accept_error(ec);
    if (accept_backoff.count() > 0) {
      spdlog::info("status: accepting connections again");
      accept_backoff = std::chrono::milliseconds(0);
    }
    if (live >= options.max_connections) {
      refuse(std::move(socket));
    } else {
      std::make_shared<Session>(std::move(socket), *this)->run();
    }
    accept();
  });
}

StatusServer::StatusServer(StatusServerOptions options, Handler handler, Endpoints endpoints)
    : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handler = std::move(handler);
  impl_->endpoints = std::move(endpoints);
  if (impl_->options.max_connections == 0) throw std::invalid_argument("status server: max_connections must be >= 1");
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind_address, ec);
  const std::string where = impl_->options.bind_address + ":" + std::to_string(impl_->options.port);
  if (ec) throw std::runtime_error("status server: bad address " + where);
  const tcp::endpoint endpoint(address, impl_->options.port);
  tcp::acceptor& acceptor = impl_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  // TCP listeners may reuse the address (TIME_WAIT after a restart); two live listeners on one
  // port still fail to bind.
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec && address.is_v6()) acceptor.set_option(asio::ip::v6_only(false), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("status server: cannot listen on " + where + ": " + ec.message());
  impl_->port = acceptor.local_endpoint().port();
}

StatusServer::~StatusServer() { stop(); }

void StatusServer::start() {
  if (impl_->thread.joinable()) return;
  impl_->accept();
  impl_->thread = std::thread([this] {
    set_thread_name("motl-status");
    impl_->io.run();
  });
  if (impl_->options.feed != nullptr) {  // connected once the thread runs, disconnected by stop()
    Impl* impl = impl_.get();
    impl->options.feed->connect([impl](std::shared_ptr<const ViewFrame> frame) {
      std::lock_guard<std::mutex> lock(impl->latest_mutex);
      if (impl->latest) impl->frames_superseded.fetch_add(1, std::memory_order_relaxed);
      impl->latest = std::move(frame);  // a frame not yet broadcast is replaced
      if (impl->broadcast_queued) return;
      impl->broadcast_queued = true;
      asio::post(impl->io, [impl] {
        std::shared_ptr<const ViewFrame> next;
        {
          std::lock_guard<std::mutex> guard(impl->latest_mutex);
          next = std::move(impl->latest);
          impl->broadcast_queued = false;
        }
        if (next) impl->broadcast(next);
      });
    });
  }
}

void StatusServer::stop() {
  if (!impl_->thread.joinable()) return;
  if (impl_->options.feed != nullptr) impl_->options.feed->disconnect();
  asio::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->accept_timer.cancel();
    const std::vector<std::shared_ptr<StreamSession>> streams(impl_->streams.begin(), impl_->streams.end());
    for (const auto& stream : streams) stream->close();
    impl_->io.stop();  // drops sessions in flight: shutting down, nobody waits for them
  });
  impl_->thread.join();
}

std::uint16_t StatusServer::port() const { return impl_->port; }

std::uint64_t StatusServer::requests() const { return impl_->requests.load(std::memory_order_relaxed); }

StatusServerStats StatusServer::stats() const {
  StatusServerStats s;
  s.requests = impl_->requests.load(std::memory_order_relaxed);
  s.refused = impl_->refused.load(std::memory_order_relaxed);
  s.accept_errors = impl_->accept_errors.load(std::memory_order_relaxed);
  s.timed_out = impl_->timed_out.load(std::memory_order_relaxed);
  s.connections = impl_->connections.load(std::memory_order_relaxed);
  s.viewers = impl_->viewers.load(std::memory_order_relaxed);
  s.viewers_total = impl_->viewers_total.load(std::memory_order_relaxed);
  s.viewers_cut = impl_->viewers_cut.load(std::memory_order_relaxed);
  s.frames_offered = impl_->frames_offered.load(std::memory_order_relaxed);
  s.frames_sent = impl_->frames_sent.load(std::memory_order_relaxed);
  s.frames_dropped = impl_->frames_dropped.load(std::memory_order_relaxed);
  s.frames_superseded = impl_->frames_superseded.load(std::memory_order_relaxed);
  return s;
}

}  // namespace motl::daemon
