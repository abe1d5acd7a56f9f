// ViewerServer over real sockets on 127.0.0.1: the page and scripts it serves, the SSE stream (a
// late client's catch-up, two clients at once), the port rules, bad input on POST /message and
// on the socket, a client that stops reading while 10 000 frames are published, and the token
// beyond loopback (refused without it, served with it in the query or its cookie).
#include "dac/systems/visualization/viewer_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include <gtest/gtest.h>

#include "dac/systems/visualization/viewer_page.h"
#include "support/text_file.h"
#include "systems/visualization/viewer_messages.h"

namespace dac::visualization {
namespace {

using test_support::ReadFile;

using testing::CloudMessage;
using testing::FrameMessage;
using testing::SceneMessage;
using testing::SseReader;
using testing::SurfaceMessage;

void Publish(ViewerServer& s, const nlohmann::json& m) {
  s.Publish(m["type"].get<std::string>(), m.dump());
}

// A raw TCP connection to the server.
class RawSocket {
 public:
  RawSocket(int port, int receive_buffer = 0) {
    fd_ = socket(AF_INET, SOCK_STREAM, 0);
    if (receive_buffer > 0) {
      setsockopt(fd_, SOL_SOCKET, SO_RCVBUF, &receive_buffer, sizeof receive_buffer);
    }
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<std::uint16_t>(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  }
  ~RawSocket() { close(fd_); }
  bool connected() const { return connected_; }
  void Send(const std::string& s) {
    ASSERT_EQ(send(fd_, s.data(), s.size(), MSG_NOSIGNAL), static_cast<ssize_t>(s.size()));
  }
  // Reads until the peer closes or `timeout_s` passes.
  std::string ReadAll(double timeout_s) {
    timeval tv{static_cast<long>(timeout_s),
               static_cast<long>(1e6 * (timeout_s - static_cast<long>(timeout_s)))};
    setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    std::string out;
    char buffer[4096];
    while (true) {
      const ssize_t n = recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) break;
      out.append(buffer, static_cast<std::size_t>(n));
    }
    return out;
  }

 private:
  int fd_ = -1;
  bool connected_ = false;
};

TEST(ViewerServer, ServesThePageAndItsScriptsFromTheLibraryAndLibjsThree) {
  ViewerServer server;
  httplib::Client client("127.0.0.1", server.port());
  auto page = client.Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<script src=\"three.min.js\">"), std::string::npos);
  EXPECT_NE(page->body.find("<script src=\"viewer.js\">"), std::string::npos);
  EXPECT_NE(page->body.find("id=\"dac-view\""), std::string::npos);
  auto js = client.Get("/viewer.js");
  ASSERT_TRUE(js);
  EXPECT_EQ(js->body, std::string(ViewerJs()));
  EXPECT_NE(js->body.find("EventSource('/events')"), std::string::npos);
  auto three = client.Get("/three.min.js");
  ASSERT_TRUE(three);
  EXPECT_EQ(three->body, ReadFile(std::string(DAC_THREE_JS_DIR) + "/three.min.js"));
  auto orbit = client.Get("/OrbitControls.js");
  ASSERT_TRUE(orbit);
  EXPECT_EQ(orbit->body,
            ReadFile(std::string(DAC_THREE_JS_DIR) + "/examples/js/controls/OrbitControls.js"));
  EXPECT_NE(orbit->body.find("THREE.OrbitControls"), std::string::npos);
}

TEST(ViewerServer, BindsLoopbackAndPortZeroPicksAFreePort) {
  ViewerServer a, b;
  EXPECT_EQ(a.bind_address(), "127.0.0.1");
  EXPECT_GT(a.port(), 0);
  EXPECT_GT(b.port(), 0);
  EXPECT_NE(a.port(), b.port());
  EXPECT_EQ(a.url(), "http://127.0.0.1:" + std::to_string(a.port()) + "/");
}

TEST(ViewerServer, BeyondLoopbackEveryRequestNeedsTheTokenOthersGet403AndAreCounted) {
  ViewerServerOptions o;
  o.bind_address = "0.0.0.0";  // every interface: reachable from other hosts
  ViewerServer server(o);
  ASSERT_TRUE(server.requires_token());
  const std::string token = server.token();
  EXPECT_EQ(token.size(), 32u);
  EXPECT_EQ(token.find_first_not_of("0123456789abcdef"), std::string::npos) << token;
  EXPECT_EQ(server.url(), "http://127.0.0.1:" + std::to_string(server.port()) + "/?token=" + token);
  EXPECT_NE(ViewerServer(o).token(), token);  // each server its own

  httplib::Client client("127.0.0.1", server.port());
  client.set_read_timeout(2, 0);
  for (const char* path : {"/", "/index.html", "/viewer.js", "/three.min.js"}) {
    const auto r = client.Get(path);
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->status, 403) << path;
    EXPECT_EQ(r->body.find("<html"), std::string::npos) << path;
  }
  // The stream: only its status is read (a stream that were served would never end).
  int events_status = 0;
  client.Get(
      "/events",
      [&events_status](const httplib::Response& r) {
        events_status = r.status;
        return false;
      },
      [](const char*, std::size_t) { return false; });
  EXPECT_EQ(events_status, 403);
  const auto wrong = client.Get(("/?token=" + std::string(32, '0')).c_str());
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 403);
  const auto shorter = client.Get(("/?token=" + token.substr(0, 31)).c_str());
  ASSERT_TRUE(shorter);
  EXPECT_EQ(shorter->status, 403);
  const httplib::Headers bad_cookie = {{"Cookie", "dac_viewer_token=" + std::string(32, 'f')}};
  const auto cookie_refused = client.Get("/viewer.js", bad_cookie);
  ASSERT_TRUE(cookie_refused);
  EXPECT_EQ(cookie_refused->status, 403);
  const auto post = client.Post("/message", R"({"type":"test_report"})", "application/json");
  ASSERT_TRUE(post);
  EXPECT_EQ(post->status, 403);
  EXPECT_EQ(server.refused_requests(), 9u);
  EXPECT_FALSE(server.last_test_report().has_value());

  // With the token in the query (the printed URL): served, and the cookie set for the page.
  const auto page = client.Get(("/?token=" + token).c_str());
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("<html"), std::string::npos);
  const std::string set_cookie = page->get_header_value("Set-Cookie");
  EXPECT_NE(set_cookie.find("dac_viewer_token=" + token), std::string::npos) << set_cookie;
  EXPECT_NE(set_cookie.find("HttpOnly"), std::string::npos) << set_cookie;
  // The page's own requests carry the cookie.
  const httplib::Headers cookie = {{"Cookie", "other=1; dac_viewer_token=" + token}};
  const auto script = client.Get("/viewer.js", cookie);
  ASSERT_TRUE(script);
  EXPECT_EQ(script->status, 200);
  const auto report =
      client.Post("/message", cookie, R"({"type":"test_report","ok":true})", "application/json");
  ASSERT_TRUE(report);
  EXPECT_EQ(report->status, 204);
  EXPECT_TRUE(server.last_test_report().has_value());
  EXPECT_EQ(server.refused_requests(), 9u);
}

TEST(ViewerServer, OnLoopbackNoTokenIsAskedUnlessOneIsGiven) {
  ViewerServer open;
  EXPECT_FALSE(open.requires_token());
  EXPECT_EQ(open.token(), "");
  httplib::Client a("127.0.0.1", open.port());
  const auto served = a.Get("/");
  ASSERT_TRUE(served);
  EXPECT_EQ(served->status, 200);
  EXPECT_EQ(open.refused_requests(), 0u);

  ViewerServerOptions o;
  o.token = "a-token-of-my-own";
  ViewerServer closed(o);
  EXPECT_TRUE(closed.requires_token());
  httplib::Client b("127.0.0.1", closed.port());
  const auto refused = b.Get("/");
  ASSERT_TRUE(refused);
  EXPECT_EQ(refused->status, 403);
  const auto with = b.Get("/?token=a-token-of-my-own");
  ASSERT_TRUE(with);
  EXPECT_EQ(with->status, 200);
  EXPECT_EQ(closed.refused_requests(), 1u);
}

TEST(ViewerServer, APortInUseThrowsNamingTheAddressAndThePort) {
  ViewerServer first;
  ViewerServerOptions o;
  o.port = first.port();
  try {
    ViewerServer second(o);
    FAIL() << "a second server bound port " << o.port;
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("127.0.0.1:" + std::to_string(o.port)), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find("in use"), std::string::npos) << e.what();
  }
  // The first one still serves.
  httplib::Client client("127.0.0.1", first.port());
  auto r = client.Get("/");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(ViewerServer, RejectsBadOptions) {
  ViewerServerOptions o;
  o.port = 70000;
  EXPECT_THROW(ViewerServer{o}, std::invalid_argument);
  o = {};
  o.client_queue = 0;
  EXPECT_THROW(ViewerServer{o}, std::invalid_argument);
  o = {};
  o.thread_nice = 20;
  EXPECT_THROW(ViewerServer{o}, std::invalid_argument);
  o = {};
  o.bind_address = "203.0.113.77";  // not an address of this host
  EXPECT_THROW(ViewerServer{o}, std::runtime_error);
}

TEST(ViewerServer, ALateClientFirstGetsTheSceneAndTheLatestCloudSurfaceAndFrameThenTheStream) {
  ViewerServer server;
  Publish(server, SceneMessage(3));
  Publish(server, CloudMessage(0.0, 4));
  Publish(server, SurfaceMessage(0.0));
  Publish(server, FrameMessage(0, 3));
  Publish(server, CloudMessage(0.1, 5));
  Publish(server, FrameMessage(1, 3));
  SseReader reader("127.0.0.1", server.port());
  ASSERT_EQ(reader.WaitFor(4, 10), 4u);
  Publish(server, FrameMessage(2, 3));
  ASSERT_EQ(reader.WaitFor(5, 10), 5u);
  const auto e = reader.events();
  EXPECT_EQ(e[0], SceneMessage(3).dump());
  EXPECT_EQ(e[1], CloudMessage(0.1, 5).dump());
  EXPECT_EQ(e[2], SurfaceMessage(0.0).dump());
  EXPECT_EQ(e[3], FrameMessage(1, 3).dump());
  EXPECT_EQ(e[4], FrameMessage(2, 3).dump());
  EXPECT_EQ(server.total_clients(), 1u);
  EXPECT_EQ(server.dropped_frames(), 0u);
}

TEST(ViewerServer, TwoClientsAtOnceBothGetTheSceneAndTheFrames) {
  ViewerServer server;
  Publish(server, SceneMessage(2));
  SseReader a("127.0.0.1", server.port());
  SseReader b("127.0.0.1", server.port());
  ASSERT_EQ(a.WaitFor(1, 10), 1u);
  ASSERT_EQ(b.WaitFor(1, 10), 1u);
  for (int k = 0; k < 20; ++k) Publish(server, FrameMessage(k, 2));
  ASSERT_EQ(a.WaitFor(21, 10), 21u);
  ASSERT_EQ(b.WaitFor(21, 10), 21u);
  EXPECT_EQ(a.events(), b.events());
  EXPECT_EQ(a.events()[0], SceneMessage(2).dump());
  EXPECT_EQ(a.events()[20], FrameMessage(19, 2).dump());
  EXPECT_EQ(server.num_clients(), 2);
  a.Close();
  b.Close();
}

TEST(ViewerServer, ClientsBeyondMaxClientsGet503AndTheOthersKeepTheirStream) {
  ViewerServerOptions o;
  o.max_clients = 1;
  ViewerServer server(o);
  Publish(server, SceneMessage(1));
  SseReader a("127.0.0.1", server.port());
  ASSERT_EQ(a.WaitFor(1, 10), 1u);
  httplib::Client b("127.0.0.1", server.port());
  auto r = b.Get("/events");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 503);
  Publish(server, FrameMessage(0, 1));
  EXPECT_EQ(a.WaitFor(2, 10), 2u);
  EXPECT_EQ(server.total_clients(), 1u);
}

TEST(ViewerServer, MalformedAndUnknownMessagesAreIgnoredAndCountedATestReportIsKept) {
  ViewerServer server;
  httplib::Client client("127.0.0.1", server.port());
  const char* bad[] = {
      "not json",      "[1, 2, 3]", "{\"type\": \"nope\"}",     "{\"no\": \"type\"}",
      "{\"type\": 7}", "",          "{\"type\":\"test_report\""};
  for (const char* body : bad) {
    auto r = client.Post("/message", body, "application/json");
    ASSERT_TRUE(r) << body;
    EXPECT_EQ(r->status, 400) << body;
  }
  EXPECT_EQ(server.ignored_messages(), std::size(bad));
  EXPECT_FALSE(server.last_test_report().has_value());
  auto r = client.Post("/message", R"({"type":"test_report","links":3})", "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  ASSERT_TRUE(server.last_test_report().has_value());
  EXPECT_EQ(nlohmann::json::parse(*server.last_test_report())["links"], 3);
  EXPECT_EQ(server.ignored_messages(), std::size(bad));
}

TEST(ViewerServer, AMessageNestedTooDeepIsIgnoredAndTheServerGoesOn) {
  // Close to the 1 MiB payload limit: ~260 000 levels of arrays inside a test report.
  ViewerServer server;
  httplib::Client client("127.0.0.1", server.port());
  constexpr int kLevels = 260'000;
  const std::string deep = R"({"type":"test_report","links":)" + std::string(kLevels, '[') +
                           std::string(kLevels, ']') + "}";
  auto r = client.Post("/message", deep, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 400);
  EXPECT_EQ(server.ignored_messages(), 1u);
  EXPECT_FALSE(server.last_test_report().has_value());
  // 60 levels are a message like any other.
  const std::string nested =
      R"({"type":"test_report","links":)" + std::string(60, '[') + std::string(60, ']') + "}";
  r = client.Post("/message", nested, "application/json");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 204);
  ASSERT_TRUE(server.last_test_report().has_value());
  EXPECT_EQ(server.ignored_messages(), 1u);
}

TEST(ViewerServer, GarbageOnTheSocketIsRejectedAndCountedAndTheServerGoesOn) {
  ViewerServer server;
  {
    RawSocket s(server.port());
    ASSERT_TRUE(s.connected());
    s.Send(std::string("\x00\xff\x13 GARBAGE /// \r\n\r\n", 18));
    const std::string answer = s.ReadAll(5);
    EXPECT_NE(answer.find("400"), std::string::npos) << answer;
  }
  {
    RawSocket s(server.port());
    s.Send("GET /no-such-file HTTP/1.1\r\nHost: x\r\nConnection: close\r\n\r\n");
    EXPECT_NE(s.ReadAll(5).find("404"), std::string::npos);
  }
  {
    RawSocket s(server.port());  // connects, sends half a request, hangs up
    s.Send("POST /message HTTP/1.1\r\nContent-Length: 1000\r\n\r\n{\"ty");
  }
  EXPECT_GE(server.rejected_requests(), 2u);
  httplib::Client client("127.0.0.1", server.port());
  auto r = client.Get("/viewer.js");
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
}

TEST(ViewerServer, AClientThatStopsReadingNeverBlocksPublishItsFramesAreDroppedAndCounted) {
  ViewerServerOptions o;
  o.client_queue = 64;
  ViewerServer server(o);
  Publish(server, SceneMessage(8));
  RawSocket stalled(server.port(), /*receive_buffer=*/4096);
  stalled.Send("GET /events HTTP/1.1\r\nHost: x\r\n\r\n");  // and never reads
  SseReader reading("127.0.0.1", server.port());
  ASSERT_EQ(reading.WaitFor(1, 10), 1u);
  for (int i = 0; i < 200 && server.num_clients() < 2; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  ASSERT_EQ(server.num_clients(), 2);
  constexpr int kFrames = 10'000;
  for (int k = 0; k < kFrames; ++k) Publish(server, FrameMessage(k, 8));
  EXPECT_EQ(server.published(), kFrames + 1u);
  // The stalled client can hold at most its queue and what the sockets buffer; the rest of its
  // frames are dropped.
  EXPECT_GT(server.dropped_frames(), 0u);
  EXPECT_LE(server.dropped_frames(), 2u * kFrames);
  // Stop ends both streams and returns although one client never read.
  server.Stop();
  EXPECT_EQ(server.num_clients(), 0);
  reading.Close();
  EXPECT_GE(reading.events().size(), 1u);
}

TEST(ViewerServer, StopWithConnectedClientsReturnsAndIsIdempotent) {
  ViewerServer server;
  Publish(server, SceneMessage(1));
  SseReader a("127.0.0.1", server.port());
  SseReader b("127.0.0.1", server.port());
  ASSERT_EQ(a.WaitFor(1, 10), 1u);
  ASSERT_EQ(b.WaitFor(1, 10), 1u);
  server.Stop();
  server.Stop();
  Publish(server, FrameMessage(0, 1));  // after Stop: nothing, no crash
  EXPECT_EQ(server.num_clients(), 0);
}

}  // namespace
}  // namespace dac::visualization
