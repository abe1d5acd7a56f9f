#pragma once
/// ViewerServer — the browser viewer's web server: an in-process HTTP server (cpp-httplib) that
/// is a ViewerSink. Every message the feed publishes is pushed to the connected browsers as a
/// server-sent event (one `data:` line per message, the message's own JSON).
///
///   GET  /                  the viewer page (web/viewer.html, built into the library)
///   GET  /viewer.js         the page's script (web/viewer.js, built into the library)
///   GET  /three.min.js      three.js and its OrbitControls, read from Debian's libjs-three
///   GET  /OrbitControls.js  (the folder CMake found: DAC_THREE_JS_DIR)
///   GET  /events            the SSE stream: a client first gets the current scene, the latest
///                           cloud, surface and frame, then every message as it is published
///   POST /message           client → server JSON {"type": ...}; a known type ("test_report")
///                           is kept (last_test_report()); anything else is ignored and counted
///
/// Publish never waits on the network: it copies the message into each client's bounded queue
/// and returns. A client whose queue is full (it reads slower than frames arrive, or stopped
/// reading) loses frames, counted by dropped_frames(); a newer cloud or surface replaces one still
/// queued; a scene is always delivered. Each client's queue is drained by its own server thread.
///
/// The server binds 127.0.0.1 unless `bind_address` says otherwise (opening the viewer to other
/// hosts is explicit). Beyond loopback it is closed by a token, as Jupyter does: bound to any
/// other address (0.0.0.0 included), every request must carry the token, in the query
/// (`?token=…`, which url() includes) or in the cookie `dac_viewer_token` that the server sets
/// when a request brings it in the query (so the page's own requests, /events included, carry it).
/// Others get 403 and are counted (refused_requests()). The token is 32 random hex digits
/// (libsodium's randombytes), or `token` if given; on loopback no token is asked unless `token`
/// is given. Tokens are compared in constant time. Request bodies are bounded (1 MiB) and SSE
/// clients too (max_clients). Port 0 picks a free port (port() is the bound one); a port in use
/// throws std::runtime_error naming the address and the port. Stop() (also the destructor) ends
/// every stream and joins the server's threads.

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>

#include "dac/systems/visualization/viewer_sink.h"

namespace dac::visualization {

struct ViewerServerOptions {
  std::string bind_address = "127.0.0.1";
  int port = 0;                    ///< 0: a free port
  std::size_t client_queue = 256;  ///< messages queued per client before frames are dropped
  int max_clients = 8;             ///< SSE clients at once; more get 503
  /// The access token; empty: a random one beyond loopback, none on loopback.
  std::string token;
  /// The server threads' nice value (Linux, 0..19; best effort): serving a browser must not
  /// take the CPU from the loop on a busy machine.
  int thread_nice = 10;
};

class ViewerServer final : public ViewerSink {
 public:
  /// Binds and starts serving. Throws std::runtime_error if the address cannot be bound (naming
  /// it and the port) or std::invalid_argument for a bad option.
  explicit ViewerServer(ViewerServerOptions options = {});
  ~ViewerServer() override;
  ViewerServer(const ViewerServer&) = delete;
  ViewerServer& operator=(const ViewerServer&) = delete;

  void Publish(std::string_view type, const std::string& json) override;

  /// Ends every stream and stops the server; idempotent.
  void Stop();

  int port() const;
  const std::string& bind_address() const;
  /// http://ADDRESS:PORT/ (ADDRESS 127.0.0.1 when bound to every interface, 0.0.0.0 or ::),
  /// followed by ?token=… when the server asks for one.
  std::string url() const;
  /// True when every request must carry token().
  bool requires_token() const;
  /// The token ("" when none is asked).
  const std::string& token() const;
  /// Requests refused with 403 for a missing or wrong token.
  std::uint64_t refused_requests() const;

  /// Frames not delivered to some client because its queue was full (summed over clients).
  std::uint64_t dropped_frames() const;
  /// POST /message bodies that were not JSON objects with a known "type".
  std::uint64_t ignored_messages() const;
  /// Requests the server answered with an error status (unparsable requests, unknown paths).
  std::uint64_t rejected_requests() const;
  /// SSE clients connected now, and ever.
  int num_clients() const;
  std::uint64_t total_clients() const;
  /// Messages published.
  std::uint64_t published() const;

  /// The body of the last "test_report" message (JSON text), if one came.
  std::optional<std::string> last_test_report() const;
  /// Waits up to `timeout_s` for a test report; returns it, or nothing on timeout.
  std::optional<std::string> WaitForTestReport(double timeout_s) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace dac::visualization
