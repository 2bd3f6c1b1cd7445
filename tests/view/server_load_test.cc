// The web app's server under hostile and busy clients (issue 12, docs/web.md "Budgets" and
// "Speed"): raw sockets on 127.0.0.1 against a WebServer on a free port. Every test is bounded in
// connections and time (a few seconds); the latency bounds are generous next to what is measured
// (printed as "figure:" lines for docs/web.md).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "imhap/view/server.h"

namespace imhap {
namespace {

using Json = nlohmann::json;
using Clock = std::chrono::steady_clock;
using std::chrono::milliseconds;

const std::string kSource = IMHAP_SOURCE_DIR;

// the bounds are for release builds; sanitizer builds run the same work 5-10 times slower
#if defined(__SANITIZE_ADDRESS__)
constexpr double kSlow = 5.0;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
constexpr double kSlow = 5.0;
#else
constexpr double kSlow = 1.0;
#endif
#else
constexpr double kSlow = 1.0;
#endif

double Ms(Clock::duration d) { return std::chrono::duration<double, std::milli>(d).count(); }

double Percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const std::size_t i = std::min(v.size() - 1, std::size_t(p * double(v.size() - 1) + 0.5));
  return v[i];
}

struct RawResponse {
  int status = 0;
  std::map<std::string, std::string> headers;  // names in lower case
  std::string body;
  std::string header(const std::string& name) const {
    auto it = headers.find(name);
    return it == headers.end() ? std::string() : it->second;
  }
};

// One TCP connection to 127.0.0.1:port, every wait bounded.
class Raw {
 public:
  explicit Raw(int port) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(std::uint16_t(port));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    connected_ = fd_ >= 0 && ::connect(fd_, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    int yes = 1;
    if (connected_) ::setsockopt(fd_, IPPROTO_TCP, TCP_NODELAY, &yes, sizeof yes);
  }
  ~Raw() {
    if (fd_ >= 0) ::close(fd_);
  }
  Raw(const Raw&) = delete;
  Raw& operator=(const Raw&) = delete;

  bool connected() const { return connected_; }
  int fd() const { return fd_; }

  bool Send(std::string_view data) {
    std::size_t done = 0;
    while (done < data.size()) {
      const ssize_t n = ::send(fd_, data.data() + done, data.size() - done, MSG_NOSIGNAL);
      if (n <= 0) return false;
      done += std::size_t(n);
    }
    return true;
  }
  // waits at most `timeout` for the socket to be readable
  bool Readable(milliseconds timeout) {
    if (!buffer_.empty()) return true;
    pollfd p{fd_, POLLIN, 0};
    return ::poll(&p, 1, int(timeout.count())) > 0;
  }
  // one answer (Content-Length framed); nullopt when it does not come within `timeout`
  std::optional<RawResponse> Read(milliseconds timeout = milliseconds(5000)) {
    const auto until = Clock::now() + timeout;
    std::size_t head_end;
    while ((head_end = buffer_.find("\r\n\r\n")) == std::string::npos) {
      if (!Fill(until)) return std::nullopt;
    }
    RawResponse r;
    std::istringstream head(buffer_.substr(0, head_end));
    std::string line;
    std::getline(head, line);
    if (line.rfind("HTTP/1.1 ", 0) != 0) return std::nullopt;
    r.status = std::atoi(line.c_str() + 9);
    while (std::getline(head, line)) {
      if (!line.empty() && line.back() == '\r') line.pop_back();
      const std::size_t colon = line.find(':');
      if (colon == std::string::npos) continue;
      std::string name = line.substr(0, colon);
      std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return char(std::tolower(c)); });
      std::string value = line.substr(colon + 1);
      value.erase(0, value.find_first_not_of(' '));
      r.headers[name] = value;
    }
    const std::size_t length = std::size_t(std::atoll(r.header("content-length").c_str()));
    while (buffer_.size() < head_end + 4 + length) {
      if (!Fill(until)) return std::nullopt;
    }
    r.body = buffer_.substr(head_end + 4, length);
    buffer_.erase(0, head_end + 4 + length);
    return r;
  }
  // whether the server closes the connection within `timeout` (what it sends meanwhile is kept)
  bool ClosedWithin(milliseconds timeout) {
    const auto until = Clock::now() + timeout;
    for (;;) {
      const auto left = std::chrono::duration_cast<milliseconds>(until - Clock::now()).count();
      if (left <= 0) return false;
      pollfd p{fd_, POLLIN, 0};
      if (::poll(&p, 1, int(left)) <= 0) return false;
      char buf[65536];
      const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
      if (n <= 0) return true;
      buffer_.append(buf, std::size_t(n));
    }
  }
  const std::string& received() const { return buffer_; }

 private:
  bool Fill(Clock::time_point until) {
    const auto left = std::chrono::duration_cast<milliseconds>(until - Clock::now()).count();
    if (left <= 0) return false;
    pollfd p{fd_, POLLIN, 0};
    if (::poll(&p, 1, int(left)) <= 0) return false;
    char buf[65536];
    const ssize_t n = ::recv(fd_, buf, sizeof buf, 0);
    if (n <= 0) return false;
    buffer_.append(buf, std::size_t(n));
    return true;
  }

  int fd_ = -1;
  bool connected_ = false;
  std::string buffer_;
};

// a server on a free port in a thread; or, with IMHAP_TEST_SERVER_PORT set, a server already
// running there (`imhap serve --port N`, to run these tests against another build: the tests that
// need other options than the defaults skip)
int ExternalPort() {
  const char* port = std::getenv("IMHAP_TEST_SERVER_PORT");
  return port ? std::atoi(port) : 0;
}
#define IMHAP_SKIP_IF_EXTERNAL() \
  if (ExternalPort()) GTEST_SKIP() << "needs its own server options"

class Running {
 public:
  explicit Running(ServeOptions options = {}) {
    if ((external_ = ExternalPort()) != 0) {
      bound_ = true;
      return;
    }
    options.port = 0;
    options.web_dir = kSource + "/web";
    server_ = std::make_unique<WebServer>(options);
    bound_ = static_cast<bool>(server_->Bind());
    if (bound_) thread_ = std::thread([this] { server_->Run(); });
  }
  ~Running() {
    if (!server_) return;
    server_->Stop();
    if (thread_.joinable()) thread_.join();
  }
  bool bound() const { return bound_; }
  int port() const { return external_ ? external_ : server_->port(); }
  std::string host() const { return "127.0.0.1:" + std::to_string(port()); }

 private:
  std::unique_ptr<WebServer> server_;
  std::thread thread_;
  bool bound_ = false;
  int external_ = 0;
};

std::string Get(const std::string& host, const std::string& path, const std::string& extra = {}) {
  return "GET " + path + " HTTP/1.1\r\nHost: " + host + "\r\n" + extra + "\r\n";
}
std::string Post(const std::string& host, const std::string& path, const std::string& body,
                 const std::string& extra = "Content-Type: application/json\r\n") {
  return "POST " + path + " HTTP/1.1\r\nHost: " + host + "\r\n" + extra +
         "Content-Length: " + std::to_string(body.size()) + "\r\n\r\n" + body;
}

// one GET on a new connection; its time in ms, or a negative number when no answer came
double TimedGet(int port, const std::string& host, const std::string& path, int* status = nullptr) {
  const auto t0 = Clock::now();
  Raw c(port);
  if (!c.connected() || !c.Send(Get(host, path))) return -1.0;
  auto r = c.Read(milliseconds(2000));
  if (!r) return -1.0;
  if (status) *status = r->status;
  return Ms(Clock::now() - t0);
}

std::string GzipBytes(const std::string& data) {
  z_stream z{};
  EXPECT_EQ(deflateInit2(&z, 9, Z_DEFLATED, 15 + 16, 9, Z_DEFAULT_STRATEGY), Z_OK);
  std::string out(deflateBound(&z, uLong(data.size())), '\0');
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  z.next_out = reinterpret_cast<Bytef*>(out.data());
  z.avail_out = uInt(out.size());
  EXPECT_EQ(deflate(&z, Z_FINISH), Z_STREAM_END);
  out.resize(z.total_out);
  deflateEnd(&z);
  return out;
}

std::string Gunzip(const std::string& data) {
  z_stream z{};
  EXPECT_EQ(inflateInit2(&z, 15 + 16), Z_OK);
  std::string out;
  char buf[65536];
  z.next_in = reinterpret_cast<Bytef*>(const_cast<char*>(data.data()));
  z.avail_in = uInt(data.size());
  int r = Z_OK;
  while (r == Z_OK) {
    z.next_out = reinterpret_cast<Bytef*>(buf);
    z.avail_out = sizeof buf;
    r = inflate(&z, Z_NO_FLUSH);
    out.append(buf, sizeof buf - z.avail_out);
  }
  inflateEnd(&z);
  EXPECT_EQ(r, Z_STREAM_END);
  return out;
}

const std::string kFig15 =
    R"({"sequence": [{"motion": "stand-up", "parameters": {"chair_height": 0.45}},
                     {"motion": "walk", "parameters": {"steps": 4, "step_length": 0.65}},
                     {"motion": "squat", "parameters": {"hip_height": 0.45}},
                     {"motion": "crouch-walk", "parameters": {"steps": 4, "step_length": 0.40}},
                     {"motion": "rise"}], "body": "adult-male", "fps": 60})";

// --- 1. slow and idle connections ---------------------------------------------------------------

// n connections that send a request head a byte at a time, and n that send nothing: a GET on a
// new connection still answers within 100 ms, every time, while they drip
void GetsAnswerBeside(int n) {
  Running server;
  ASSERT_TRUE(server.bound());
  const std::string head = "GET /api/bodies HTTP/1.1\r\nHost: " + server.host() + "\r\nX-Slow: ";
  std::vector<std::unique_ptr<Raw>> slow, idle;
  for (int i = 0; i < n; ++i) {
    slow.push_back(std::make_unique<Raw>(server.port()));
    idle.push_back(std::make_unique<Raw>(server.port()));
    ASSERT_TRUE(slow.back()->connected() && idle.back()->connected());
    ASSERT_TRUE(slow.back()->Send(head));
  }
  std::atomic<bool> done{false};
  std::thread drip([&] {
    // a header byte every 1.5 s from each (the issue's clients: one every 3 s)
    for (int round = 0; round < 4 && !done; ++round) {
      for (int k = 0; k < 15 && !done; ++k) std::this_thread::sleep_for(milliseconds(100));
      for (auto& c : slow) c->Send("x");
    }
  });
  std::this_thread::sleep_for(milliseconds(200));
  std::vector<double> times;
  for (int i = 0; i < 20; ++i) {
    int status = 0;
    const double ms = TimedGet(server.port(), server.host(), i % 2 ? "/api/bodies" : "/", &status);
    if (ms < 0.0) {
      ADD_FAILURE() << "GET " << i << " got no answer within 2 s with " << n << " slow and " << n
                    << " idle connections open";
      break;
    }
    EXPECT_EQ(status, 200);
    times.push_back(ms);
    std::this_thread::sleep_for(milliseconds(100));
  }
  done = true;
  drip.join();
  if (times.empty()) return;
  const double worst = *std::max_element(times.begin(), times.end());
  std::printf("figure: %d slow + %d idle connections: GET p50 %.2f ms, max %.2f ms (%zu GETs)\n", n, n,
              Percentile(times, 0.5), worst, times.size());
  EXPECT_LT(worst, 100.0 * kSlow);
}

TEST(ServerLoad, GetAnswersWithin100msBeside8SlowAnd8IdleConnections) { GetsAnswerBeside(8); }
TEST(ServerLoad, GetAnswersWithin100msBeside64SlowAnd64IdleConnections) { GetsAnswerBeside(64); }

TEST(ServerLoad, SlowRequestHeadsGet408AndIdleConnectionsClose) {
  IMHAP_SKIP_IF_EXTERNAL();
  ServeOptions options;
  options.request_timeout_seconds = 0.5;
  options.idle_timeout_seconds = 0.5;
  Running server(options);
  ASSERT_TRUE(server.bound());
  Raw slow(server.port()), idle(server.port());
  ASSERT_TRUE(slow.Send("GET / HTTP/1.1\r\nHost: " + server.host() + "\r\n"));
  const auto t0 = Clock::now();
  std::thread drip([&] {
    for (int i = 0; i < 10; ++i) {
      std::this_thread::sleep_for(milliseconds(150));
      if (!slow.Send("X")) break;  // a byte every 150 ms: each recv alone would never time out
    }
  });
  EXPECT_TRUE(idle.ClosedWithin(milliseconds(2000)));
  EXPECT_TRUE(slow.ClosedWithin(milliseconds(2000)));
  const double ms = Ms(Clock::now() - t0);
  drip.join();
  EXPECT_EQ(slow.received().rfind("HTTP/1.1 408", 0), 0u) << slow.received();
  EXPECT_NE(slow.received().find("request_timeout_seconds"), std::string::npos);
  EXPECT_LT(ms, 1500.0);
}

// --- 5. keep-alive latency ------------------------------------------------------------------------

TEST(ServerLoad, KeepAliveGetP50Under2ms) {
  Running server;
  ASSERT_TRUE(server.bound());
  Raw c(server.port());
  ASSERT_TRUE(c.connected());
  std::vector<double> times;
  for (int i = 0; i < 300; ++i) {
    const auto t0 = Clock::now();
    ASSERT_TRUE(c.Send(Get(server.host(), "/api/bodies")));
    auto r = c.Read(milliseconds(2000));
    ASSERT_TRUE(r) << "request " << i;
    ASSERT_EQ(r->status, 200);
    times.push_back(Ms(Clock::now() - t0));
  }
  std::printf("figure: keep-alive GET /api/bodies, one connection: p50 %.3f ms, p99 %.3f ms (%zu requests)\n",
              Percentile(times, 0.5), Percentile(times, 0.99), times.size());
  EXPECT_LT(Percentile(times, 0.5), 2.0 * kSlow);
}

TEST(ServerLoad, ThirtyTwoClientsP99Under50ms) {
  Running server;
  ASSERT_TRUE(server.bound());
  constexpr int kClients = 32, kRequests = 25;
  std::vector<std::vector<double>> times(kClients);
  std::atomic<int> failures{0};
  std::vector<std::thread> clients;
  for (int k = 0; k < kClients; ++k) {
    clients.emplace_back([&, k] {
      Raw c(server.port());
      for (int i = 0; i < kRequests; ++i) {
        const auto t0 = Clock::now();
        auto r =
            c.Send(Get(server.host(), i % 5 == 0 ? "/" : "/api/bodies")) ? c.Read(milliseconds(3000)) : std::nullopt;
        if (!r || r->status != 200) {
          ++failures;
          return;
        }
        times[k].push_back(Ms(Clock::now() - t0));
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(failures.load(), 0);
  std::vector<double> all;
  for (const auto& t : times) all.insert(all.end(), t.begin(), t.end());
  std::printf("figure: %d keep-alive clients x %d GETs: p50 %.3f ms, p99 %.3f ms\n", kClients, kRequests,
              Percentile(all, 0.5), Percentile(all, 0.99));
  EXPECT_EQ(all.size(), std::size_t(kClients * kRequests));
  EXPECT_LT(Percentile(all, 0.99), 50.0 * kSlow);
}

// --- 3. bodies held to the limit while they stream -----------------------------------------------

TEST(ServerBodies, ChunkedBodyIsRefusedAtTheLimitWhileStreaming) {
  Running server;
  ASSERT_TRUE(server.bound());
  Raw c(server.port());
  ASSERT_TRUE(c.Send("POST /api/generate HTTP/1.1\r\nHost: " + server.host() +
                     "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n"));
  const std::string chunk = "10000\r\n" + std::string(0x10000, ' ') + "\r\n";
  std::size_t sent = 0;
  const auto t0 = Clock::now();
  // up to 64 MB, until the server answers
  while (sent < (std::size_t(64) << 20) && !c.Readable(milliseconds(0))) {
    if (!c.Send(chunk)) break;
    sent += 0x10000;
  }
  auto r = c.Read(milliseconds(3000));
  ASSERT_TRUE(r);
  std::printf("figure: chunked body: 413 after %zu kB sent, %.1f ms\n", sent >> 10, Ms(Clock::now() - t0));
  EXPECT_EQ(r->status, 413);
  EXPECT_NE(r->body.find("max_body_bytes"), std::string::npos) << r->body;
  EXPECT_LT(sent, std::size_t(16) << 20);  // the 1 MB limit plus what the socket buffers hold
}

TEST(ServerBodies, GzipBodyIsRefusedAtTheLimitWhileInflating) {
  Running server;
  ASSERT_TRUE(server.bound());
  // 64 MB of spaces: ~64 kB compressed, under the limit as sent
  const std::string bomb = GzipBytes(std::string(std::size_t(64) << 20, ' '));
  ASSERT_LT(bomb.size(), std::size_t(1) << 20);
  Raw c(server.port());
  const auto t0 = Clock::now();
  ASSERT_TRUE(c.Send(
      Post(server.host(), "/api/generate", bomb, "Content-Type: application/json\r\nContent-Encoding: gzip\r\n")));
  auto r = c.Read(milliseconds(3000));
  ASSERT_TRUE(r);
  const double ms = Ms(Clock::now() - t0);
  std::printf("figure: gzip body of %zu kB inflating to 64 MB: 413 in %.1f ms\n", bomb.size() >> 10, ms);
  EXPECT_EQ(r->status, 413);
  EXPECT_NE(r->body.find("once inflated"), std::string::npos) << r->body;
  EXPECT_LT(ms, 1000.0 * kSlow);

  // a small gzip body is read as its JSON
  Raw ok(server.port());
  ASSERT_TRUE(ok.Send(Post(server.host(), "/api/generate", GzipBytes(R"({"motion": "squat", "fps": 30})"),
                           "Content-Type: application/json\r\nContent-Encoding: gzip\r\n")));
  auto good = ok.Read();
  ASSERT_TRUE(good);
  EXPECT_EQ(good->status, 200) << good->body;
}

TEST(ServerBodies, UnboundableEncodingsAndLengthsAreRefusedBeforeTheBody) {
  Running server;
  ASSERT_TRUE(server.bound());
  {
    Raw c(server.port());
    ASSERT_TRUE(c.Send(Post(server.host(), "/api/generate", "xxxx",
                            "Content-Type: application/json\r\nContent-Encoding: compress\r\n")));
    auto r = c.Read();
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 415);
    EXPECT_NE(r->body.find("Content-Encoding"), std::string::npos);
  }
  {
    // a 64 MB Content-Length: answered at once, without waiting for (or reading) the body
    Raw c(server.port());
    const auto t0 = Clock::now();
    ASSERT_TRUE(c.Send("POST /api/generate HTTP/1.1\r\nHost: " + server.host() +
                       "\r\nContent-Type: application/json\r\nContent-Length: 67108864\r\n\r\n{"));
    auto r = c.Read(milliseconds(2000));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 413);
    EXPECT_NE(r->body.find("67108864"), std::string::npos) << r->body;
    EXPECT_LT(Ms(Clock::now() - t0), 1000.0 * kSlow);
    EXPECT_TRUE(c.ClosedWithin(milliseconds(2000)));
  }
  {
    // another method's chunked body is never read
    Raw c(server.port());
    ASSERT_TRUE(c.Send("PUT /api/generate HTTP/1.1\r\nHost: " + server.host() +
                       "\r\nContent-Type: application/json\r\nTransfer-Encoding: chunked\r\n\r\n10\r\n"));
    auto r = c.Read(milliseconds(2000));
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 405);
    EXPECT_EQ(r->header("allow"), "POST");
  }
}

// --- 2. budgets -----------------------------------------------------------------------------------

TEST(ServerBudget, FramesOverTheBudgetAreRefusedInUnder1s) {
  Running server;
  ASSERT_TRUE(server.bound());
  struct Case {
    std::string path, body;
  };
  // the issue's 93-byte request (1.45 GB, a 361 MB answer before) and a 13 kB sequence (~240 GB)
  std::string sequence = R"({"sequence": [)";
  for (int i = 0; i < 100; ++i)
    sequence += std::string(i ? "," : "") + R"({"motion":"walk","parameters":{"steps":200,"cadence":20}})";
  sequence += R"(], "fps": 1000})";
  const std::string walk = R"({"motion":"walk","parameters":{"steps":200,"cadence":20},"fps":1000})";
  for (const Case& k :
       {Case{"/api/generate", walk}, Case{"/api/generate", sequence}, Case{"/api/export?format=glb", walk},
        Case{"/api/generate", R"({"motion":"walk","parameters":{"steps":200,"cadence":20},"fps":60})"}}) {
    Raw c(server.port());
    const auto t0 = Clock::now();
    ASSERT_TRUE(c.Send(Post(server.host(), k.path, k.body)));
    auto r = c.Read(milliseconds(5000));
    ASSERT_TRUE(r) << k.body.substr(0, 80);
    const double ms = Ms(Clock::now() - t0);
    std::printf("figure: %s (%zu bytes): %d in %.1f ms: %s\n", k.path.c_str(), k.body.size(), r->status, ms,
                r->body.substr(0, 200).c_str());
    EXPECT_EQ(r->status, 422) << r->body;
    EXPECT_NE(r->body.find("max_frames"), std::string::npos) << r->body;
    EXPECT_NE(r->body.find("20 000"), std::string::npos) << r->body;
    EXPECT_LT(ms, 1000.0 * kSlow);
  }
  // within the budget: 4 steps at 1000 fps
  Raw c(server.port());
  ASSERT_TRUE(c.Send(Post(server.host(), "/api/generate", R"({"motion":"walk","parameters":{"steps":4},"fps":1000})")));
  auto r = c.Read(milliseconds(10000));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200) << r->body.substr(0, 300);
  const Json clip = Json::parse(r->body);
  EXPECT_GT(clip["frame_count"].get<int>(), 2000);
  EXPECT_LE(clip["frame_count"].get<int>(), 20000);
}

std::string WalledScene(int boxes) {
  // the goal walled in by a ring of boxes, the rest scattered far away
  Json scene = Json::parse(R"({"body": "adult-male", "fps": 30, "start": {"position": [0, 0]},
                               "goal": {"position": [6, 0]}, "obstacles": []})");
  for (int i = 0; i < boxes; ++i) {
    const double a = 2.0 * 3.141592653589793 * i / boxes;
    scene["obstacles"].push_back({{"name", "b" + std::to_string(i)},
                                  {"kind", "blocking"},
                                  {"center", {6.0 + 1.0 * std::cos(a), 0.5, 1.0 * std::sin(a)}},
                                  {"size", {0.2, 1.0, 0.2}},
                                  {"yaw", 0}});
  }
  return scene.dump();
}

TEST(ServerBudget, PlanObstaclesOverTheBudgetAreRefusedInUnder1s) {
  Running server;
  ASSERT_TRUE(server.bound());
  const std::string body = WalledScene(int(ServeOptions{}.max_obstacles) + 1);
  ASSERT_LT(body.size(), std::size_t(1) << 20);
  Raw c(server.port());
  const auto t0 = Clock::now();
  ASSERT_TRUE(c.Send(Post(server.host(), "/api/plan", body)));
  auto r = c.Read(milliseconds(5000));
  ASSERT_TRUE(r);
  const double ms = Ms(Clock::now() - t0);
  std::printf("figure: plan of %zu obstacles (%zu kB): %d in %.1f ms\n", ServeOptions{}.max_obstacles + 1,
              body.size() >> 10, r->status, ms);
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_NE(r->body.find("max_obstacles"), std::string::npos) << r->body;
  EXPECT_EQ(Json::parse(r->body)["field"], "obstacles");
  EXPECT_LT(ms, 1000.0 * kSlow);
}

TEST(ServerBudget, PlansThatWouldOverrunTheFramesAreRefusedBeforePlanning) {
  Running server;
  ASSERT_TRUE(server.bound());
  // a goal 2 km away: at least 100 000 frames at 60 fps
  Raw c(server.port());
  const auto t0 = Clock::now();
  ASSERT_TRUE(c.Send(Post(server.host(), "/api/plan",
                          R"({"fps": 60, "start": {"position": [0, 0]}, "goal": {"position": [0, 2000]}})")));
  auto r = c.Read(milliseconds(5000));
  ASSERT_TRUE(r);
  const double ms = Ms(Clock::now() - t0);
  std::printf("figure: plan of a 2 km walk: %d in %.1f ms: %s\n", r->status, ms, r->body.c_str());
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_NE(r->body.find("max_frames"), std::string::npos) << r->body;
  EXPECT_NE(r->body.find("2000.0 m"), std::string::npos) << r->body;
  EXPECT_LT(ms, 1000.0 * kSlow);
}

TEST(ServerBudget, PlansOverTheDeadlineAreRefusedAtTheDeadline) {
  IMHAP_SKIP_IF_EXTERNAL();
  ServeOptions options;
  options.plan_deadline_seconds = 0.001;  // the office plan takes far longer
  Running server(options);
  ASSERT_TRUE(server.bound());
  std::ifstream in(kSource + "/examples/scenes/office.json");
  std::stringstream office;
  office << in.rdbuf();
  Raw c(server.port());
  const auto t0 = Clock::now();
  ASSERT_TRUE(c.Send(Post(server.host(), "/api/plan", office.str())));
  auto r = c.Read(milliseconds(5000));
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 422) << r->body;
  EXPECT_NE(r->body.find("plan_deadline_seconds"), std::string::npos) << r->body;
  EXPECT_LT(Ms(Clock::now() - t0), 1000.0 * kSlow);
  // the abandoned plan finishes on its own; the server still answers
  std::this_thread::sleep_for(milliseconds(50));
  int status = 0;
  EXPECT_GE(TimedGet(server.port(), server.host(), "/api/bodies", &status), 0.0);
  EXPECT_EQ(status, 200);
}

// --- 6. origin, host, headers ---------------------------------------------------------------------

TEST(ServerSecurity, CrossOriginPostsAndForeignHostsAreRefused) {
  Running server;
  ASSERT_TRUE(server.bound());
  const std::string body = R"({"motion": "squat", "fps": 10})";
  struct Case {
    std::string request;
    int status;
    std::string says;
  };
  const std::string h = server.host(), port = std::to_string(server.port());
  const std::vector<Case> cases = {
      // what a page of another site can send without a preflight
      {Post(h, "/api/generate", body, "Content-Type: text/plain\r\n"), 415, "application/json"},
      {Post(h, "/api/generate", "motion=squat", "Content-Type: application/x-www-form-urlencoded\r\n"), 415,
       "application/json"},
      {Post(h, "/api/generate", body, "Content-Type: multipart/form-data; boundary=x\r\n"), 415, "application/json"},
      {Post(h, "/api/generate", body, ""), 415, "Content-Type"},
      {Post(h, "/api/generate", body, "Content-Type: application/json\r\nOrigin: http://evil.example\r\n"), 403,
       "evil.example"},
      {Post(h, "/api/generate", body, "Content-Type: application/json\r\nOrigin: null\r\n"), 403, "cross-origin"},
      {Post(h, "/api/generate", body, "Content-Type: application/json\r\nSec-Fetch-Site: cross-site\r\n"), 403,
       "cross-site"},
      // DNS rebinding: another name, or another port
      {Get("evil.example:" + port, "/api/bodies"), 421, "DNS rebinding"},
      {Get("evil.example", "/"), 421, "evil.example"},
      {Get("127.0.0.1:1", "/"), 421, "port " + port},
      {Post("evil.example:" + port, "/api/generate", body), 421, "Host"},
      {"GET / HTTP/1.1\r\n\r\n", 400, "Host"},
      // our own page
      {Post(h, "/api/generate", body,
            "Content-Type: application/json\r\nOrigin: http://" + h + "\r\nSec-Fetch-Site: same-origin\r\n"),
       200, "frames"},
      {Post(h, "/api/generate", body, "Content-Type: application/json; charset=utf-8\r\n"), 200, "frames"},
      {Get("localhost:" + port, "/api/bodies"), 200, "adult-male"},
      {Get("[::1]:" + port, "/api/bodies"), 200, "adult-male"},
      {Get("LOCALHOST:" + port, "/api/bodies"), 200, "adult-male"},
  };
  for (const Case& k : cases) {
    Raw c(server.port());
    ASSERT_TRUE(c.Send(k.request));
    auto r = c.Read();
    ASSERT_TRUE(r) << k.request;
    EXPECT_EQ(r->status, k.status) << k.request << "\n" << r->body;
    EXPECT_NE(r->body.find(k.says), std::string::npos) << k.request << "\n" << r->body.substr(0, 300);
  }
}

TEST(ServerSecurity, EveryAnswerSendsCspAndFrameHeaders) {
  Running server;
  ASSERT_TRUE(server.bound());
  for (const std::string path : {"/", "/src/app.js", "/api/bodies", "/nothing"}) {
    Raw c(server.port());
    ASSERT_TRUE(c.Send(Get(server.host(), path)));
    auto r = c.Read();
    ASSERT_TRUE(r) << path;
    EXPECT_EQ(r->header("x-frame-options"), "DENY") << path;
    EXPECT_EQ(r->header("x-content-type-options"), "nosniff") << path;
    const std::string csp = r->header("content-security-policy");
    EXPECT_NE(csp.find("frame-ancestors 'none'"), std::string::npos) << path << ": " << csp;
    if (path == "/") {
      EXPECT_EQ(r->status, 200);
      EXPECT_EQ(csp.rfind("default-src 'self'; script-src 'self' 'sha256-", 0), 0u) << csp;  // the import map
      EXPECT_NE(csp.find("object-src 'none'"), std::string::npos) << csp;
    } else {
      EXPECT_EQ(csp.find("'self'"), std::string::npos) << path << ": " << csp;
    }
  }
}

// --- 7. compression is cheap -----------------------------------------------------------------------

TEST(ServerSpeed, AnswersAreGzippedQuicklyNotBrotli) {
  IMHAP_SKIP_IF_EXTERNAL();
  ServeOptions options;
  options.gzip_loopback = true;  // what a client on another machine gets
  Running server(options);
  ASSERT_TRUE(server.bound());
  const std::string accept = "Accept-Encoding: gzip, deflate, br\r\n";
  Raw plain(server.port()), packed(server.port());
  ASSERT_TRUE(plain.Send(Post(server.host(), "/api/generate", kFig15)));
  auto identity = plain.Read(milliseconds(10000));
  ASSERT_TRUE(identity);
  ASSERT_EQ(identity->status, 200);
  EXPECT_EQ(identity->header("content-encoding"), "");
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    ASSERT_TRUE(
        packed.Send(Post(server.host(), "/api/generate", kFig15, "Content-Type: application/json\r\n" + accept)));
    auto r = packed.Read(milliseconds(10000));
    ASSERT_TRUE(r);
    times.push_back(Ms(Clock::now() - t0));
    ASSERT_EQ(r->status, 200);
    ASSERT_EQ(r->header("content-encoding"), "gzip");
    EXPECT_EQ(Gunzip(r->body), identity->body);
    if (i == 0)
      std::printf("figure: Fig. 15 answer %zu kB, gzipped %zu kB\n", identity->body.size() >> 10, r->body.size() >> 10);
  }
  std::vector<double> plain_times;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    ASSERT_TRUE(plain.Send(Post(server.host(), "/api/generate", kFig15)));
    ASSERT_TRUE(plain.Read(milliseconds(10000)));
    plain_times.push_back(Ms(Clock::now() - t0));
  }
  std::printf(
      "figure: Fig. 15 generate over the socket: with Accept-Encoding br (gzipped) median %.1f ms, max %.1f ms; "
      "without, median %.1f ms\n",
      Percentile(times, 0.5), *std::max_element(times.begin(), times.end()), Percentile(plain_times, 0.5));
  EXPECT_LT(Percentile(times, 0.5), 150.0 * kSlow);
  // the page's scripts too
  Raw js(server.port());
  ASSERT_TRUE(js.Send(Get(server.host(), "/src/app.js", accept)));
  auto r = js.Read();
  ASSERT_TRUE(r);
  EXPECT_EQ(r->status, 200);
  EXPECT_EQ(r->header("content-encoding"), "gzip");
}

TEST(ServerSpeed, LoopbackAnswersAreNeitherBrotliNorGzipAndFast) {
  Running server;
  ASSERT_TRUE(server.bound());
  Raw c(server.port());
  std::vector<double> times;
  for (int i = 0; i < 5; ++i) {
    const auto t0 = Clock::now();
    ASSERT_TRUE(c.Send(Post(server.host(), "/api/generate", kFig15,
                            "Content-Type: application/json\r\nAccept-Encoding: gzip, deflate, br\r\n")));
    auto r = c.Read(milliseconds(10000));
    ASSERT_TRUE(r);
    times.push_back(Ms(Clock::now() - t0));
    ASSERT_EQ(r->status, 200);
    EXPECT_EQ(r->header("content-encoding"), "");
    EXPECT_EQ(Json::parse(r->body)["frame_count"], 661);
  }
  std::printf("figure: Fig. 15 generate on loopback with Accept-Encoding br: median %.1f ms, max %.1f ms\n",
              Percentile(times, 0.5), *std::max_element(times.begin(), times.end()));
  EXPECT_LT(Percentile(times, 0.5), 150.0 * kSlow);
}

// --- 8. a used port --------------------------------------------------------------------------------

TEST(ServerBind, ASecondServerOnAUsedPortFailsWithAddressInUse) {
  Running first;
  ASSERT_TRUE(first.bound());
  if (!ExternalPort()) {
    ServeOptions options;
    options.port = first.port();
    options.web_dir = kSource + "/web";
    WebServer second(options);
    const Status bound = second.Bind();
    ASSERT_FALSE(bound);
    EXPECT_NE(bound.error().message.find("address in use"), std::string::npos) << bound.error().message;
    EXPECT_NE(bound.error().message.find(std::to_string(first.port())), std::string::npos) << bound.error().message;
  }

  // the command: exit 2 with the message (timeout's 124 if it served instead)
  const std::string out = testing::TempDir() + "/imhap-serve-used-port.txt";
  const std::string command = "timeout 20 '" + std::string(IMHAP_CLI) + "' serve --port " +
                              std::to_string(first.port()) + " --web-dir '" + kSource + "/web' > '" + out + "' 2>&1";
  const int status = std::system(command.c_str());
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 2);
  std::ifstream in(out);
  std::stringstream text;
  text << in.rdbuf();
  EXPECT_NE(text.str().find("address in use"), std::string::npos) << text.str();
}

}  // namespace
}  // namespace imhap
