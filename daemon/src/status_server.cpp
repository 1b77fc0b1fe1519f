#include "motl/daemon/status_server.hpp"

#include <atomic>
#include <istream>
#include <stdexcept>
#include <thread>
#include <utility>

#include <boost/asio.hpp>

namespace motl::daemon {
namespace {

namespace asio = boost::asio;
using asio::ip::tcp;

constexpr std::size_t kMaxRequestHeaderBytes = 8192;

std::string response(int code, const char* reason, const std::string& content_type, const std::string& body,
                     const char* extra_headers = "") {
  std::string r = "HTTP/1.1 " + std::to_string(code) + " " + reason + "\r\n";
  r += "Content-Type: " + content_type + "\r\n";
  r += "Content-Length: " + std::to_string(body.size()) + "\r\n";
  r += "Cache-Control: no-store\r\n";
  r += extra_headers;
  r += "Connection: close\r\n\r\n";
  r += body;
  return r;
}

std::string error_response(int code, const char* reason, const char* extra_headers = "") {
  return response(code, reason, "application/json", std::string("{\"error\":\"") + reason + "\"}\n", extra_headers);
}

// One client: read the header (bounded, with a deadline), answer, close.
class Session : public std::enable_shared_from_this<Session> {
 public:
  Session(tcp::socket socket, const StatusServer::Handler& handler, std::chrono::milliseconds timeout,
          std::atomic<std::uint64_t>& requests)
      : socket_(std::move(socket)),
        timer_(socket_.get_executor()),
        buffer_(kMaxRequestHeaderBytes),
        handler_(handler),
        timeout_(timeout),
        requests_(requests) {}

  void run() {
    auto self = shared_from_this();
    timer_.expires_after(timeout_);
    timer_.async_wait([self](const boost::system::error_code& ec) {
      if (!ec) self->close();
    });
    asio::async_read_until(socket_, buffer_, "\r\n\r\n",
                           [self](const boost::system::error_code& ec, std::size_t) { self->on_header(ec); });
  }

 private:
  void on_header(const boost::system::error_code& ec) {
    if (ec == asio::error::not_found) return answer(error_response(431, "Request Header Fields Too Large"));
    if (ec) return close();
    std::istream in(&buffer_);
    std::string method, target, version;
    in >> method >> target >> version;
    if (method.empty() || target.empty() || version.rfind("HTTP/1.", 0) != 0)
      return answer(error_response(400, "Bad Request"));
    const std::string path = target.substr(0, target.find('?'));
    if (method != "GET") return answer(error_response(405, "Method Not Allowed", "Allow: GET\r\n"));
    if (path != "/status") return answer(error_response(404, "Not Found"));
    try {
      answer(response(200, "OK", "application/json", handler_()));
    } catch (const std::exception&) {
      answer(error_response(500, "Internal Server Error"));
    }
  }

  void answer(std::string text) {
    requests_.fetch_add(1, std::memory_order_relaxed);
    out_ = std::move(text);
    auto self = shared_from_this();
    asio::async_write(socket_, asio::buffer(out_),
                      [self](const boost::system::error_code&, std::size_t) { self->close(); });
  }

  void close() {
    boost::system::error_code ignored;
    timer_.cancel();
    socket_.shutdown(tcp::socket::shutdown_both, ignored);
    socket_.close(ignored);
  }

  tcp::socket socket_;
  asio::steady_timer timer_;
  asio::streambuf buffer_;
  const StatusServer::Handler& handler_;
  std::chrono::milliseconds timeout_;
  std::atomic<std::uint64_t>& requests_;
  std::string out_;
};

}  // namespace

struct StatusServer::Impl {
  StatusServerOptions options;
  Handler handler;
  asio::io_context io;
  tcp::acceptor acceptor{io};
  std::thread thread;
  std::atomic<std::uint64_t> requests{0};
  std::uint16_t port = 0;

  void accept() {
    acceptor.async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
      if (ec == asio::error::operation_aborted || !acceptor.is_open()) return;
      if (!ec) std::make_shared<Session>(std::move(socket), handler, options.client_timeout, requests)->run();
      accept();
    });
  }
};

StatusServer::StatusServer(StatusServerOptions options, Handler handler) : impl_(std::make_unique<Impl>()) {
  impl_->options = std::move(options);
  impl_->handler = std::move(handler);
  boost::system::error_code ec;
  const auto address = asio::ip::make_address(impl_->options.bind_address, ec);
  const std::string where = impl_->options.bind_address + ":" + std::to_string(impl_->options.port);
  if (ec) throw std::runtime_error("status server: bad address " + where);
  const tcp::endpoint endpoint(address, impl_->options.port);
  tcp::acceptor& acceptor = impl_->acceptor;
  acceptor.open(endpoint.protocol(), ec);
  if (!ec) acceptor.set_option(tcp::acceptor::reuse_address(true), ec);
  if (!ec) acceptor.bind(endpoint, ec);
  if (!ec) acceptor.listen(asio::socket_base::max_listen_connections, ec);
  if (ec) throw std::runtime_error("status server: cannot listen on " + where + ": " + ec.message());
  impl_->port = acceptor.local_endpoint().port();
}

StatusServer::~StatusServer() { stop(); }

void StatusServer::start() {
  if (impl_->thread.joinable()) return;
  impl_->accept();
  impl_->thread = std::thread([this] { impl_->io.run(); });
}

void StatusServer::stop() {
  if (!impl_->thread.joinable()) return;
  asio::post(impl_->io, [this] {
    boost::system::error_code ignored;
    impl_->acceptor.close(ignored);
    impl_->io.stop();  // drops sessions in flight: shutting down, nobody waits for them
  });
  impl_->thread.join();
}

std::uint16_t StatusServer::port() const { return impl_->port; }

std::uint64_t StatusServer::requests() const { return impl_->requests.load(std::memory_order_relaxed); }

}  // namespace motl::daemon
