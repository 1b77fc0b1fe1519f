#pragma once
// Routing of the status endpoint's HTTP requests (README "GET /status"), without any I/O, so that
// it can be tested and fuzzed on its own (tests/fuzz/http_request_fuzz.cpp). The request is
// parsed by Boost.Beast's HTTP/1.x parser, the same one the server reads with.
// Pure functions, thread-safe.

#include <cstddef>
#include <string_view>

namespace motl::daemon {

// Longest request head the server reads (request line and header fields).
inline constexpr std::size_t kMaxRequestHeaderBytes = 8192;

enum class HttpRoute {
  kIncomplete,        // the head has not ended yet (route_request only)
  kBadRequest,        // 400: not an HTTP/1.x request head
  kHeaderTooLarge,    // 431: the head is longer than kMaxRequestHeaderBytes
  kMethodNotAllowed,  // 405: a method other than GET
  kNotFound,          // 404 here: a path other than /status (the server then looks it up among its extra endpoints, e.g. /metrics)
  kStatus,            // 200: GET /status (any query string)
};

// A parsed request line.
HttpRoute route_target(std::string_view method, std::string_view target);

// `bytes`: what a client sent so far, from the start of the request line.
HttpRoute route_request(std::string_view bytes);

}  // namespace motl::daemon
