// TCP and pseudo-terminal transports of the simulated UTM-30LX (Boost.Asio on one thread).

#include "motl/sim/scip_transport.hpp"

#include <fcntl.h>
#include <poll.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <termios.h>
#include <unistd.h>

#include <array>
#include <boost/asio.hpp>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <mutex>
#include <optional>
#include <stdexcept>
#include <thread>

namespace motl::sim {

namespace asio = boost::asio;
using asio::ip::tcp;
using Clock = std::chrono::steady_clock;

namespace {

constexpr auto kPtyRetry = std::chrono::milliseconds(20);  // poll for a client opening the pty
constexpr std::size_t kReadBytes = 4096;

TimeNs now_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(Clock::now().time_since_epoch()).count();
}

void add(ResponderCounters& sum, const ResponderCounters& c) {
  sum.commands += c.commands;
  sum.error_replies += c.error_replies;
  sum.sweeps += c.sweeps;
  sum.scans_sent += c.scans_sent;
  sum.scans_garbled += c.scans_garbled;
  sum.scans_bad_sum += c.scans_bad_sum;
  sum.scans_stalled += c.scans_stalled;
  sum.bytes_sent += c.bytes_sent;
}

std::runtime_error error(const std::string& address, const std::string& what) {
  return std::runtime_error("SCIP simulator " + address + ": " + what);
}

}  // namespace

struct ScipServer::Impl {
  Impl(ScanSource& s, ScipServerOptions o) : source(s), options(std::move(o)) {}

  ScanSource& source;
  ScipServerOptions options;
  asio::io_context io;
  asio::steady_timer sweep_timer{io};
  asio::steady_timer pty_timer{io};  // EIO retry and replug
  Clock::time_point next_sweep;
  bool tcp_mode = true;
  std::thread thread;
  bool started = false;
  bool stopped = false;

  // TCP.
  std::optional<tcp::acceptor> acceptor;
  tcp::socket client{io};
  std::uint16_t bound_port = 0;
  // pty.
  std::string path;
  std::optional<asio::posix::stream_descriptor> master;
  bool pty_attached = false;

  // Per connection (TCP) or per device (pty); `generation` tells handlers of a closed one apart.
  std::unique_ptr<ScipResponder> responder;
  ResponderCounters retired;
  std::uint64_t generation = 0;
  std::array<char, kReadBytes> read_buffer{};
  std::string pending;
  std::string in_flight;
  bool writing = false;
  bool drop_at_next_sweep = false;
  bool malfunction = false;  // the laser's, kept across connections
  TimeNs stall_until_ns = 0;  // kept across connections too
  std::string scratch;

  ScipServerCounters counts;  // server thread
  mutable std::mutex mutex;
  ScipServerCounters published;

  // --- setup ---
  void open();
  void open_tcp(const std::string& host_port);
  void plug();
  bool replug();  // false (and retried later) when the device cannot be created
  void unplug();
  void new_responder(bool power_cycle);
  // --- I/O ---
  void accept();
  void read();
  void on_read(std::uint64_t gen, const boost::system::error_code& ec, std::size_t n);
  void send(std::string& bytes);
  void write_next();
  bool attached();
  void close_client();
  void drop_client();
  void schedule_sweep();
  void do_sweep();
  void publish();
  void shutdown();
};

void ScipServer::Impl::open() {
  const std::string& a = options.address;
  if (a.rfind("tcp:", 0) == 0) {
    open_tcp(a.substr(4));
  } else if (a.rfind("pty:", 0) == 0 && a.size() > 4) {
    tcp_mode = false;
    path = a.substr(4);
    plug();
  } else {
    throw error(a, "expected tcp:HOST:PORT or pty:PATH");
  }
  new_responder(false);
}

void ScipServer::Impl::open_tcp(const std::string& host_port) {
  const std::size_t colon = host_port.rfind(':');
  if (colon == std::string::npos) throw error(options.address, "expected tcp:HOST:PORT");
  try {
    tcp::resolver resolver(io);
    const auto endpoints = resolver.resolve(host_port.substr(0, colon), host_port.substr(colon + 1),
                                            tcp::resolver::passive | tcp::resolver::numeric_service);
    const tcp::endpoint endpoint = *endpoints.begin();
    acceptor.emplace(io);
    acceptor->open(endpoint.protocol());
    acceptor->set_option(tcp::acceptor::reuse_address(true));
    acceptor->bind(endpoint);
    acceptor->listen(1);
    bound_port = acceptor->local_endpoint().port();
  } catch (const boost::system::system_error& e) {
    throw error(options.address, e.what());
  }
}

void ScipServer::Impl::plug() {
  const int fd = posix_openpt(O_RDWR | O_NOCTTY);
  if (fd < 0) throw error(options.address, std::string("posix_openpt: ") + std::strerror(errno));
  char slave[128];
  termios raw{};
  if (grantpt(fd) != 0 || unlockpt(fd) != 0 || ptsname_r(fd, slave, sizeof slave) != 0 || tcgetattr(fd, &raw) != 0) {
    const int e = errno;
    ::close(fd);
    throw error(options.address, std::string("pty setup: ") + std::strerror(e));
  }
  // Raw mode on the slave (a master's termios calls act on its slave): bytes pass unchanged.
  cfmakeraw(&raw);
  tcsetattr(fd, TCSANOW, &raw);
  struct stat st{};
  if (lstat(path.c_str(), &st) == 0) {
    if (!S_ISLNK(st.st_mode)) {
      ::close(fd);
      throw error(options.address, "exists and is not a symlink; not replacing it");
    }
    ::unlink(path.c_str());
  }
  if (::symlink(slave, path.c_str()) != 0) {
    const int e = errno;
    ::close(fd);
    throw error(options.address, std::string("symlink to ") + slave + ": " + std::strerror(e));
  }
  master.emplace(io, fd);
  ++generation;
  pty_attached = false;
  ++counts.plugs;
  counts.plugged = true;
}

void ScipServer::Impl::unplug() {
  if (!master) return;
  ++generation;
  boost::system::error_code ignored;
  master->close(ignored);
  master.reset();
  ::unlink(path.c_str());
  pending.clear();
  writing = false;
  if (pty_attached) ++counts.dropped_clients;
  pty_attached = false;
  counts.plugged = false;
}

bool ScipServer::Impl::replug() {
  try {
    plug();
  } catch (const std::runtime_error&) {
    pty_timer.expires_after(std::chrono::nanoseconds(options.replug_delay_ns));
    pty_timer.async_wait([this](const boost::system::error_code& e) {
      if (!e && !stopped && !master) replug();
    });
    return false;
  }
  new_responder(true);
  read();
  return true;
}

void ScipServer::Impl::new_responder(bool power_cycle) {
  if (responder) add(retired, responder->counters());
  responder = std::make_unique<ScipResponder>(source, options.faults);
  if (power_cycle) responder->restart_clock();
  if (malfunction) responder->set_malfunction(true);
  responder->stall_until(stall_until_ns);
}

void ScipServer::Impl::accept() {
  acceptor->async_accept([this](const boost::system::error_code& ec, tcp::socket socket) {
    if (ec == asio::error::operation_aborted || stopped) return;
    if (!ec) {
      if (client.is_open()) {
        boost::system::error_code ignored;
        socket.close(ignored);
        ++counts.refused;
      } else {
        client = std::move(socket);
        boost::system::error_code ignored;
        client.set_option(tcp::no_delay(true), ignored);
        ++generation;
        ++counts.connections;
        new_responder(false);  // a fresh session; the sensor's clock runs on
        read();
      }
      publish();
    }
    accept();
  });
}

void ScipServer::Impl::read() {
  const std::uint64_t gen = generation;
  const auto handler = [this, gen](const boost::system::error_code& ec, std::size_t n) { on_read(gen, ec, n); };
  if (tcp_mode) {
    client.async_read_some(asio::buffer(read_buffer), handler);
  } else if (master) {
    master->async_read_some(asio::buffer(read_buffer), handler);
  }
}

void ScipServer::Impl::on_read(std::uint64_t gen, const boost::system::error_code& ec, std::size_t n) {
  if (gen != generation || stopped) return;
  if (ec) {
    if (tcp_mode) {
      close_client();
      return;
    }
    // pty: EIO while no one has the slave open. Look again shortly.
    pty_attached = false;
    pty_timer.expires_after(kPtyRetry);
    pty_timer.async_wait([this, gen](const boost::system::error_code& e) {
      if (!e && gen == generation) read();
    });
    return;
  }
  if (!tcp_mode) pty_attached = true;
  scratch.clear();
  responder->receive(std::string_view(read_buffer.data(), n), now_ns(), scratch);
  send(scratch);
  read();
}

bool ScipServer::Impl::attached() {
  if (tcp_mode) return client.is_open();
  if (!master) return false;
  // A pty master reports POLLHUP while no one has the slave open: bytes would be lost there.
  pollfd p{master->native_handle(), POLLOUT, 0};
  if (::poll(&p, 1, 0) < 0) return false;
  pty_attached = (p.revents & POLLHUP) == 0;
  return pty_attached;
}

void ScipServer::Impl::send(std::string& bytes) {
  if (bytes.empty()) return;
  if (!attached() || pending.size() + bytes.size() > options.max_pending_bytes) {
    counts.bytes_dropped += bytes.size();
    bytes.clear();
    return;
  }
  pending += bytes;
  bytes.clear();
  if (!writing) write_next();
}

void ScipServer::Impl::write_next() {
  in_flight.swap(pending);
  pending.clear();
  writing = true;
  const std::uint64_t gen = generation;
  const auto done = [this, gen](const boost::system::error_code& ec, std::size_t) {
    if (gen != generation || stopped) return;
    writing = false;
    if (ec) {
      if (tcp_mode) close_client();
      return;  // pty: the reader went away; reads find out
    }
    if (!pending.empty()) write_next();
  };
  if (tcp_mode) {
    asio::async_write(client, asio::buffer(in_flight), done);
  } else {
    asio::async_write(*master, asio::buffer(in_flight), done);
  }
}

void ScipServer::Impl::close_client() {
  if (!client.is_open()) return;
  ++generation;
  boost::system::error_code ignored;
  client.shutdown(tcp::socket::shutdown_both, ignored);
  client.close(ignored);
  pending.clear();
  writing = false;
  publish();
}

void ScipServer::Impl::drop_client() {
  if (tcp_mode) {
    if (client.is_open()) ++counts.dropped_clients;
    close_client();
    return;
  }
  unplug();
  pty_timer.expires_after(std::chrono::nanoseconds(options.replug_delay_ns));
  pty_timer.async_wait([this](const boost::system::error_code& e) {
    if (!e && !stopped && !master) replug();
  });
}

void ScipServer::Impl::schedule_sweep() {
  next_sweep += std::chrono::nanoseconds(options.sweep_period_ns);
  const Clock::time_point now = Clock::now();
  if (next_sweep < now - std::chrono::seconds(1)) next_sweep = now;  // fell far behind: no burst
  sweep_timer.expires_at(next_sweep);
  sweep_timer.async_wait([this](const boost::system::error_code& ec) {
    if (ec || stopped) return;
    do_sweep();
    schedule_sweep();
  });
}

void ScipServer::Impl::do_sweep() {
  if (drop_at_next_sweep) {
    drop_at_next_sweep = false;
    drop_client();
  }
  scratch.clear();
  responder->sweep(now_ns(), scratch);
  send(scratch);
  if (responder->take_disconnect()) drop_at_next_sweep = true;  // after this scan went out
  publish();
}

void ScipServer::Impl::publish() {
  ScipServerCounters c = counts;
  c.responder = retired;
  if (responder) add(c.responder, responder->counters());
  c.client_attached = tcp_mode ? client.is_open() : pty_attached;
  std::lock_guard<std::mutex> lock(mutex);
  published = c;
}

void ScipServer::Impl::shutdown() {
  stopped = true;
  boost::system::error_code ignored;
  sweep_timer.cancel();
  pty_timer.cancel();
  if (acceptor) acceptor->close(ignored);
  if (client.is_open()) client.close(ignored);
  unplug();
  publish();
}

ScipServer::ScipServer(ScanSource& source, ScipServerOptions options)
    : impl_(std::make_unique<Impl>(source, std::move(options))) {
  impl_->open();
  impl_->publish();
}

ScipServer::~ScipServer() { stop(); }

void ScipServer::start() {
  Impl& m = *impl_;
  if (m.started || m.stopped) return;
  m.started = true;
  m.next_sweep = Clock::now();
  if (m.tcp_mode) m.accept();
  else m.read();
  m.schedule_sweep();
  m.thread = std::thread([&m] { m.io.run(); });
}

void ScipServer::stop() {
  Impl& m = *impl_;
  if (m.stopped) return;
  if (m.started) {
    asio::post(m.io, [&m] {
      m.shutdown();
      m.io.stop();
    });
    m.thread.join();
  } else {
    m.shutdown();
  }
}

std::uint16_t ScipServer::port() const { return impl_->bound_port; }
const std::string& ScipServer::device_path() const { return impl_->path; }

void ScipServer::stall_for(TimeNs duration_ns) {
  Impl& m = *impl_;
  asio::post(m.io, [&m, duration_ns] {
    m.stall_until_ns = now_ns() + duration_ns;
    m.responder->stall_until(m.stall_until_ns);
  });
}

void ScipServer::drop_client() {
  Impl& m = *impl_;
  asio::post(m.io, [&m] {
    m.drop_client();
    m.publish();
  });
}

void ScipServer::unplug() {
  Impl& m = *impl_;
  asio::post(m.io, [&m] {
    if (m.tcp_mode) return;
    m.unplug();
    m.publish();
  });
}

void ScipServer::replug() {
  Impl& m = *impl_;
  asio::post(m.io, [&m] {
    if (m.tcp_mode || m.master || m.stopped) return;
    m.pty_timer.cancel();
    m.replug();
    m.publish();
  });
}

void ScipServer::set_malfunction(bool on) {
  Impl& m = *impl_;
  asio::post(m.io, [&m, on] {
    m.malfunction = on;
    m.responder->set_malfunction(on);
  });
}

ScipServerCounters ScipServer::counters() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->published;
}

}  // namespace motl::sim
