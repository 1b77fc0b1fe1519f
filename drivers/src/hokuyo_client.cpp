// Live UTM-30LX transport (Boost.Asio serial port or TCP socket on the client's own thread):
// handshake, byte pump into hokuyo::Stream, reconnection with back-off.

#include "motl/drivers/hokuyo_client.hpp"
#include "motl/drivers/thread_name.hpp"

#include <algorithm>

#include <termios.h>
#include <time.h>

#include <boost/asio.hpp>
#include <cstdio>
#include <mutex>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

namespace motl::hokuyo {

namespace asio = boost::asio;
using asio::ip::tcp;
using SteadyClock = std::chrono::steady_clock;

namespace {

constexpr std::size_t kReadBytes = 8192;
constexpr auto kRateWindow = std::chrono::seconds(1);

TimeNs realtime_ns() {
  timespec t{};
  clock_gettime(CLOCK_REALTIME, &t);
  return static_cast<TimeNs>(t.tv_sec) * kNsPerS + t.tv_nsec;
}

std::string without_line_end(const std::string& command) { return command.substr(0, command.size() - 1); }

}  // namespace

const char* to_string(ClientState state) {
  switch (state) {
    case ClientState::kStopped: return "stopped";
    case ClientState::kConnecting: return "connecting";
    case ClientState::kHandshaking: return "handshaking";
    case ClientState::kStreaming: return "streaming";
    case ClientState::kBackingOff: return "backing_off";
  }
  return "unknown";
}

const char* to_string(Disconnect reason) {
  switch (reason) {
    case Disconnect::kOpenFailed: return "open_failed";
    case Disconnect::kEof: return "eof";
    case Disconnect::kIoError: return "io_error";
    case Disconnect::kHandshake: return "handshake";
    case Disconnect::kScanTimeout: return "scan_timeout";
    case Disconnect::kErrors: return "errors";
    case Disconnect::kSensorError: return "sensor_error";
  }
  return "unknown";
}

struct Client::Impl {
  Impl(ClientOptions o, SpscQueue<LaserScan>& q, LogCallback l)
      : options(std::move(o)), queue(q), log(std::move(l)), stream(options.stream), backoff(options.backoff_initial) {}

  ClientOptions options;
  SpscQueue<LaserScan>& queue;
  LogCallback log;
  bool serial = false;
  std::string path;  // serial
  std::string host;  // tcp
  std::string port;
  std::string scan_line;  // "MD0000108001000\n"

  asio::io_context io;
  asio::executor_work_guard<asio::io_context::executor_type> work = asio::make_work_guard(io);
  std::optional<tcp::socket> socket;
  std::optional<asio::serial_port> serial_port;
  asio::steady_timer deadline{io};  // connect, handshake reply, scan watchdog
  asio::steady_timer retry{io};     // back-off
  std::thread thread;
  bool started = false;
  bool stopped = false;
  std::uint64_t generation = 0;  // of the connection; handlers of a closed one do nothing

  Stream stream;
  std::vector<LaserScan> scans;
  std::vector<scip::Reply> replies;
  std::array<char, kReadBytes> rx{};
  std::string tx;
  std::vector<std::string> steps;  // handshake command lines
  std::size_t step = 0;
  bool tm2_sent = false;
  bool streamed = false;  // this connection delivered a scan while streaming
  bool attempted = false;
  std::chrono::milliseconds backoff;
  std::uint64_t consecutive_errors = 0;
  std::uint64_t parser_drops_seen = 0;
  std::string last_logged_failure;
  SteadyClock::time_point rate_start = SteadyClock::now();
  std::uint64_t rate_count = 0;

  ClientStats st;  // client thread
  mutable std::mutex mutex;
  ClientStats published;

  void connect();
  void on_open();
  void send_step();
  void read();
  void on_bytes(std::size_t n);
  void on_handshake_reply(const scip::Reply& reply);
  void deliver();
  void arm(std::chrono::milliseconds timeout, Disconnect reason, std::string what);
  void fail(Disconnect reason, const std::string& text);
  void close();
  void set_state(ClientState state);
  void publish();
  void emit(LogLevel level, const std::string& text) {
    if (log) log(level, text);
  }
  template <typename Handler>
  void async_read(Handler&& handler) {
    if (serial_port) serial_port->async_read_some(asio::buffer(rx), std::forward<Handler>(handler));
    else socket->async_read_some(asio::buffer(rx), std::forward<Handler>(handler));
  }
  template <typename Handler>
  void async_write(Handler&& handler) {
    if (serial_port) asio::async_write(*serial_port, asio::buffer(tx), std::forward<Handler>(handler));
    else asio::async_write(*socket, asio::buffer(tx), std::forward<Handler>(handler));
  }
};

void Client::Impl::set_state(ClientState state) {
  st.state = state;
  publish();
}

void Client::Impl::publish() {
  const auto now = SteadyClock::now();
  if (now - rate_start >= kRateWindow) {
    st.scan_rate_hz = static_cast<double>(rate_count) / std::chrono::duration<double>(now - rate_start).count();
    rate_start = now;
    rate_count = 0;
  }
  st.stream = stream.counters();
  st.bytes = st.stream.bytes;
  std::lock_guard<std::mutex> lock(mutex);
  published = st;
}

void Client::Impl::connect() {
  if (stopped) return;
  if (attempted) ++st.reconnects;
  if (!attempted || last_logged_failure.empty()) emit(LogLevel::kInfo, "hokuyo: connecting to " + options.address);
  attempted = true;
  streamed = false;
  ++generation;
  set_state(ClientState::kConnecting);
  boost::system::error_code ec;
  if (serial) {
    serial_port.emplace(io);
    serial_port->open(path, ec);
    if (ec) return fail(Disconnect::kOpenFailed, "cannot open " + path + ": " + ec.message());
    // Raw bytes both ways; whatever the device buffered before we came is stale.
    termios t{};
    const int fd = serial_port->native_handle();
    if (tcgetattr(fd, &t) == 0) {
      cfmakeraw(&t);
      t.c_cflag |= CLOCAL | CREAD;
      cfsetispeed(&t, B115200);  // meaningless for CDC-ACM, what urg_c sets
      cfsetospeed(&t, B115200);
      tcsetattr(fd, TCSANOW, &t);
    }
    tcflush(fd, TCIOFLUSH);
    return on_open();
  }
  tcp::resolver resolver(io);
  const auto endpoints = resolver.resolve(host, port, tcp::resolver::numeric_service, ec);
  if (ec || endpoints.empty()) return fail(Disconnect::kOpenFailed, "cannot resolve " + host + ": " + ec.message());
  socket.emplace(io);
  const std::uint64_t gen = generation;
  socket->async_connect(*endpoints.begin(), [this, gen](const boost::system::error_code& e) {
    if (gen != generation || stopped) return;
    if (e) return fail(Disconnect::kOpenFailed, "cannot connect to " + host + ":" + port + ": " + e.message());
    boost::system::error_code ignored;
    socket->set_option(tcp::no_delay(true), ignored);
    on_open();
  });
  arm(options.connect_timeout, Disconnect::kOpenFailed, "connecting to " + host + ":" + port + " timed out");
}

void Client::Impl::on_open() {
  stream.reset_connection();
  set_state(ClientState::kHandshaking);
  steps = {std::string(scip::command_line(scip::Command::kQt)), std::string(scip::command_line(scip::Command::kScip20)),
           std::string(scip::command_line(scip::Command::kPp)),  std::string(scip::command_line(scip::Command::kVv)),
           std::string(scip::command_line(scip::Command::kIi)),  std::string(scip::command_line(scip::Command::kBm)),
           scan_line};
  step = 0;
  tm2_sent = false;
  consecutive_errors = 0;
  read();
  send_step();
}

void Client::Impl::send_step() {
  tx = steps[step];
  const std::uint64_t gen = generation;
  async_write([this, gen](const boost::system::error_code& e, std::size_t) {
    if (gen != generation || stopped) return;
    if (e) fail(Disconnect::kIoError, "write failed: " + e.message());
  });
  arm(options.reply_timeout, Disconnect::kHandshake, "no reply to " + without_line_end(tx));
}

void Client::Impl::arm(std::chrono::milliseconds timeout, Disconnect reason, std::string what) {
  deadline.expires_after(timeout);
  const std::uint64_t gen = generation;
  deadline.async_wait([this, gen, reason, what = std::move(what)](const boost::system::error_code& e) {
    if (e || gen != generation || stopped) return;
    fail(reason, what);
  });
}

void Client::Impl::read() {
  const std::uint64_t gen = generation;
  async_read([this, gen](const boost::system::error_code& e, std::size_t n) {
    if (gen != generation || stopped) return;
    if (e == asio::error::eof) return fail(Disconnect::kEof, "the sensor closed the connection");
    if (e) return fail(Disconnect::kIoError, "read failed: " + e.message());
    on_bytes(n);
    if (gen == generation) read();  // unless on_bytes closed the connection
  });
}

void Client::Impl::on_bytes(std::size_t n) {
  const std::uint64_t gen = generation;
  scans.clear();
  replies.clear();
  const TimeNs lead_ns = options.timeline_lead ? std::max<TimeNs>(0, options.timeline_lead()) : 0;
  stream.add(std::string_view(rx.data(), n), realtime_ns() + lead_ns, scans, &replies);
  const std::size_t got = scans.size();
  deliver();
  for (const scip::Reply& reply : replies) {
    if (st.state == ClientState::kHandshaking) {
      on_handshake_reply(reply);
    } else if (st.state == ClientState::kStreaming) {
      const std::string_view command = reply.command();
      if ((command == "MD" || command == "ME" || command == "MS") && reply.status != "00") {
        return fail(Disconnect::kSensorError, stream.last_error());
      }
    }
    if (gen != generation) return;
  }
  // Refused replies in a row while streaming: the link is garbling everything.
  const std::uint64_t drops = stream.counters().parser_drops();
  if (st.state == ClientState::kStreaming) {
    if (got > 0) consecutive_errors = 0;
    consecutive_errors += drops - parser_drops_seen;
    if (consecutive_errors >= options.max_consecutive_errors) {
      parser_drops_seen = drops;
      return fail(Disconnect::kErrors, std::to_string(consecutive_errors) + " refused replies in a row, last: " +
                                           stream.last_error());
    }
  }
  parser_drops_seen = drops;
  publish();
}

void Client::Impl::deliver() {
  for (LaserScan& scan : scans) {
    ++st.scans;
    ++rate_count;
    if (queue.try_push(std::move(scan))) {
      ++st.pushed;
    } else {
      ++st.queue_drops;
    }
  }
  if (!scans.empty() && options.on_scan) options.on_scan();
  if (!scans.empty() && st.state == ClientState::kStreaming) {
    if (!streamed) {
      streamed = true;
      backoff = options.backoff_initial;
      last_logged_failure.clear();
    }
    arm(options.scan_timeout, Disconnect::kScanTimeout,
        "no scan for " + std::to_string(options.scan_timeout.count()) + " ms");
  }
}

void Client::Impl::on_handshake_reply(const scip::Reply& reply) {
  const std::string expected = without_line_end(steps[step]);
  if (reply.echo != expected) return;  // from a previous session
  const std::string_view s = reply.status;
  const std::string_view command = reply.command();
  bool ok = s == "00";
  if (command == "QT" && s == "0E" && !tm2_sent) {
    // Left in time-adjust mode (urg_c does the same): leave it, then QT again.
    tm2_sent = true;
    steps.insert(steps.begin() + static_cast<std::ptrdiff_t>(step), std::string(scip::command_line(scip::Command::kTm2)));
    return send_step();
  }
  if (command == "TM") ok = true;  // TM2 only leaves the mode; 03 = it had been left
  if (command == "SCIP2.0") ok = ok || s == "0E";
  if (command == "BM") ok = ok || s == "02";
  if (command == "PP") ok = ok && reply.kind == scip::ReplyKind::kParameters;
  if (command == "VV" && ok) st.version = reply.version;
  if (!ok) {
    return fail(Disconnect::kHandshake, expected + " answered " + reply.status + ": " +
                                            scip::describe_status(command, reply.status));
  }
  if (++step < steps.size()) return send_step();
  // The scan command was acknowledged: scans follow.
  set_state(ClientState::kStreaming);
  ++st.connects;
  const scip::SensorParameters& p = stream.parameters() ? *stream.parameters() : scip::SensorParameters{};
  char text[320];
  std::snprintf(text, sizeof text, "hokuyo: streaming %s from %s (%s, serial %s, firmware %s) at %s",
                expected.c_str(), p.model.c_str(), st.version ? st.version->product.c_str() : "?",
                st.version ? st.version->serial.c_str() : "?", st.version ? st.version->firmware.c_str() : "?",
                options.address.c_str());
  emit(LogLevel::kInfo, text);
  arm(options.scan_timeout, Disconnect::kScanTimeout,
      "no scan for " + std::to_string(options.scan_timeout.count()) + " ms");
}

void Client::Impl::close() {
  ++generation;
  boost::system::error_code ignored;
  deadline.cancel();
  if (socket) {
    socket->shutdown(tcp::socket::shutdown_both, ignored);
    socket->close(ignored);
    socket.reset();
  }
  if (serial_port) {
    serial_port->close(ignored);
    serial_port.reset();
  }
}

void Client::Impl::fail(Disconnect reason, const std::string& text) {
  close();
  stream.reset_connection();
  ++st.disconnects[static_cast<std::size_t>(reason)];
  st.last_error = text;
  if (streamed) backoff = options.backoff_initial;
  const std::chrono::milliseconds delay = backoff;
  backoff = std::min(options.backoff_max, backoff * 2);
  if (text != last_logged_failure) {
    emit(streamed ? LogLevel::kWarning : LogLevel::kError,
         "hokuyo: " + text + " (" + to_string(reason) + "); reconnecting in " + std::to_string(delay.count()) + " ms");
    last_logged_failure = text;
  }
  set_state(ClientState::kBackingOff);
  retry.expires_after(delay);
  retry.async_wait([this](const boost::system::error_code& e) {
    if (!e && !stopped) connect();
  });
}

Client::Client(ClientOptions options, SpscQueue<LaserScan>& queue, LogCallback log)
    : impl_(std::make_unique<Impl>(std::move(options), queue, std::move(log))) {
  Impl& m = *impl_;
  const std::string& a = m.options.address;
  if (a.rfind("serial:", 0) == 0 && a.size() > 7) {
    m.serial = true;
    m.path = a.substr(7);
  } else if (a.rfind("tcp:", 0) == 0) {
    const std::string host_port = a.substr(4);
    const std::size_t colon = host_port.rfind(':');
    const std::string port = colon == std::string::npos ? "" : host_port.substr(colon + 1);
    const bool numeric = !port.empty() && port.size() <= 5 && port.find_first_not_of("0123456789") == std::string::npos;
    if (colon == 0 || !numeric || std::stoul(port) == 0 || std::stoul(port) > 65535) {
      throw std::invalid_argument("hokuyo address '" + a + "': expected tcp:HOST:PORT");
    }
    m.host = host_port.substr(0, colon);
    m.port = port;
  } else {
    throw std::invalid_argument("hokuyo address '" + a + "': expected serial:PATH or tcp:HOST:PORT");
  }
  scip::ScanRequest request;
  request.type = m.options.intensity ? scip::ScanType::kMe : scip::ScanType::kMd;
  request.start_step = m.options.start_step;
  request.end_step = m.options.end_step;
  request.cluster_count = m.options.cluster_count;
  request.scan_interval = m.options.scan_interval;
  request.scan_count = 0;  // until QT
  const std::optional<std::string> line = scip::scan_command(request);
  if (!line || request.end_step < request.start_step) {
    throw std::invalid_argument("hokuyo scan parameters do not form a scan command");
  }
  m.scan_line = *line;
}

Client::~Client() { stop(); }

void Client::start() {
  Impl& m = *impl_;
  if (m.started) return;
  m.started = true;
  asio::post(m.io, [&m] { m.connect(); });
  m.thread = std::thread([&m] {
    set_thread_name("motl-hokuyo");
    m.io.run();
  });
}

void Client::stop() {
  Impl& m = *impl_;
  if (!m.started || m.stopped) return;
  asio::post(m.io, [&m] {
    m.stopped = true;
    m.close();
    m.retry.cancel();
    m.st.state = ClientState::kStopped;
    m.publish();
    m.work.reset();
    m.io.stop();
  });
  m.thread.join();
}

ClientStats Client::stats() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->published;
}

}  // namespace motl::hokuyo
