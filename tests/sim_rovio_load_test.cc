// The simulated Rovio under load and abuse: 8 concurrent clients x 500 requests,
// 1,000 malformed requests (raw bytes and bad parameters), 16 clients for a
// minute beside slow and 1 MB requests, all on 127.0.0.1; it keeps answering
// correctly and its memory stays bounded. And the client against replies too
// large, never ending or dripping (core/input_limits.h, docs/limits.md).

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <poll.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "core/input_limits.h"
#include "robot/rovio_client.h"
#include "robot/rovio_report.h"
#include "robot/sim_rovio.h"
// After Eigen: <httplib.h> brings <resolv.h>, whose `_res` macro breaks Eigen's headers.
#include <httplib.h>

namespace rovio {
namespace {

long ResidentKiB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = 0;
  while (status >> key) {
    if (key == "VmRSS:") {
      status >> value;
      return value;
    }
    status.ignore(1 << 12, '\n');
  }
  return -1;
}

// Sends `bytes` on a fresh connection, half-closes it and reads the reply until
// the server closes (bounded by a 2 s receive timeout). "" when nothing came back.
std::string SendRaw(int port, const std::string& bytes) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return "";
  timeval timeout{2, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  std::string reply;
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) == 0) {
    (void)!send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL);
    shutdown(fd, SHUT_WR);
    char buffer[4096];
    for (int reads = 0; reads < 1000; ++reads) {
      const ssize_t n = recv(fd, buffer, sizeof(buffer), 0);
      if (n <= 0) break;
      reply.append(buffer, static_cast<size_t>(n));
    }
  }
  close(fd);
  return reply;
}

SimRovioOptions SmallSim() {
  SimRovioOptions o;
  o.world = "range";
  o.resolution = 0;  // 176x144: the cheapest snapshots
  return o;
}

TEST(SimRovioLoad, EightClientsFiveHundredRequestsEach) {
  SimRovio sim(SmallSim());
  const int port = sim.Start(0);
  constexpr int kClients = 8, kRequests = 500;
  std::atomic<int> reports{0}, snapshots{0}, commands{0}, failures{0};
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      RovioClientOptions o;
      o.address = {"127.0.0.1", port};
      o.timeout_s = 10.0;
      o.tries = 1;  // every request must succeed the first time
      RovioClient client(o);
      for (int i = 0; i < kRequests; ++i) {
        try {
          if (i % 50 == c) {
            if (client.Snapshot().cols == 176) ++snapshots;
          } else if (i % 10 == 3) {
            client.ManualDrive(DriveCode::kStop, 5);
            ++commands;
          } else {
            if (client.GetReport().resolution == 0) ++reports;
          }
        } catch (const std::exception& e) {
          ++failures;
          ADD_FAILURE() << e.what();
        }
      }
    });
  }
  for (std::thread& t : clients) t.join();
  EXPECT_EQ(failures, 0);
  EXPECT_EQ(reports + snapshots + commands, kClients * kRequests);
  EXPECT_EQ(snapshots, kClients * kRequests / 50);
  EXPECT_EQ(sim.snapshots(), snapshots.load());
}

TEST(SimRovioLoad, AThousandMalformedRequests) {
  SimRovio sim(SmallSim());
  const int port = sim.Start(0);
  std::mt19937_64 rng(3);
  const std::vector<std::string> raw = {
      "GARBAGE\r\n\r\n",
      "GET\r\n\r\n",
      "GET /rev.cgi?Cmd=nav&action=1 HTTP/9.9\r\n\r\n",
      "GET /" + std::string(20000, 'a') + " HTTP/1.1\r\n\r\n",
      "GET /rev.cgi HTTP/1.1\r\nHost: x\r\nX-Long: " + std::string(20000, 'b') + "\r\n\r\n",
      "POST /rev.cgi HTTP/1.1\r\nContent-Length: 100000000\r\n\r\nCmd=nav",
      "POST /rev.cgi HTTP/1.1\r\nContent-Length: -5\r\n\r\n",
      "GET /rev.cgi?Cmd=nav&action=%zz%%% HTTP/1.1\r\n\r\n",
      "POST /sim/place HTTP/1.1\r\nTransfer-Encoding: chunked\r\n\r\nzz\r\n",
      "\x16\x03\x01\x02\x00\x01\x00\x01\xfc\x03\x03",  // a TLS hello
  };
  const std::vector<std::string> bad_params = {
      "/rev.cgi?Cmd=nav&action=abc", "/rev.cgi?Cmd=nav&action=18&drive=999&speed=1",
      "/rev.cgi?Cmd=nav&action=18&drive=1&speed=0", "/rev.cgi?Cmd=nav&action=18",
      "/rev.cgi?Cmd=nav&action=18&drive=17&angle=-4", "/rev.cgi?Cmd=nav&action=99",
      "/rev.cgi?Cmd=nav&action=5", "/rev.cgi?Cmd=foo&action=1", "/rev.cgi",
      "/rev.cgi?Cmd=nav&action=19&LIGHT=7", "/ChangeResolution.cgi?ResType=9", "/ChangeResolution.cgi",
      "/ChangeBrightness.cgi?Brightness=x", "/ChangeCompressRatio.cgi?Ratio=-1", "/nothing/here",
      "/Jpeg/CamImg.png"};
  const long rss_before = ResidentKiB();
  int http_answers = 0;
  for (int i = 0; i < 1000; ++i) {
    if (i % 3 == 0) {
      // Raw bytes: a listed case or random noise.
      std::string bytes = raw[(i / 3) % raw.size()];
      if ((i / 3) % 2 == 1) {
        bytes.resize(1 + rng() % 300);
        for (char& c : bytes) c = static_cast<char>(rng());
      }
      SendRaw(port, bytes);
    } else {
      httplib::Client client("127.0.0.1", port);
      client.set_read_timeout(5, 0);
      const std::string& target = bad_params[i % bad_params.size()];
      const httplib::Result r = i % 2 ? client.Get(target.c_str()) : client.Post("/sim/place", "x_m=nan&y_m=1", "application/x-www-form-urlencoded");
      ASSERT_TRUE(r) << target;
      ++http_answers;
      if (r->status == 200) {
        // The robot's own response codes, never SUCCESS for these.
        EXPECT_EQ(r->body.rfind("Cmd = nav\nresponses = ", 0), 0u) << target << ": " << r->body;
        EXPECT_NE(ParseNavResponse(r->body), kRovioSuccess) << target;
      } else {
        EXPECT_TRUE(r->status == 400 || r->status == 404) << target << ": " << r->status;
      }
    }
  }
  EXPECT_GT(http_answers, 600);
  // Still the robot it was: at the origin, answering.
  RovioClientOptions o;
  o.address = {"127.0.0.1", port};
  RovioClient client(o);
  EXPECT_EQ(client.GetReport().resolution, 0);
  EXPECT_EQ(client.Snapshot().cols, 176);
  EXPECT_DOUBLE_EQ(sim.TruePose().x_m, 0.0);
  EXPECT_LT(ResidentKiB() - rss_before, 64 * 1024);  // bounded: under 64 MB of growth
}

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

double Percentile(std::vector<double> values, double p) {
  if (values.empty()) return 0.0;
  std::sort(values.begin(), values.end());
  return values[std::min(values.size() - 1, static_cast<size_t>(p / 100.0 * values.size()))];
}

// A connected socket to 127.0.0.1:port with 2 s send and receive timeouts; -1 on failure.
int Connect(int port) {
  const int fd = socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) return -1;
  timeval timeout{2, 0};
  setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
  setsockopt(fd, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof(addr)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

// The load run's length: 60 s, or ROVIO_LOAD_SECONDS (1..600) for a quick look by hand.
double LoadSeconds() {
  const char* text = std::getenv("ROVIO_LOAD_SECONDS");
  const double seconds = text ? std::atof(text) : 60.0;
  return seconds >= 1.0 && seconds <= 600.0 ? seconds : 60.0;
}

// 16 clients for 60 s while 32 slow connections never finish a request (half a
// request line, or headers dripped a byte every 0.4 s, or nothing at all) and
// requests of 1 MB (request line, headers, body) keep coming: every well-formed
// request gets its correct reply, the slow ones are cut within the server's
// request budget (core/input_limits.h), memory stays bounded.
TEST(SimRovioLoad, SixteenClientsForAMinuteBesideSlowAndHugeRequests) {
  SimRovio sim(SmallSim());
  const int port = sim.Start(0);
  {
    RovioClientOptions o;
    o.address = {"127.0.0.1", port};
    RovioClient warm(o);
    warm.Snapshot();  // the renderer's first frame, before the memory baseline
  }
  const long rss_before = ResidentKiB();
  const double seconds = LoadSeconds();
  const Clock::time_point start = Clock::now();
  const auto running = [&] { return SecondsSince(start) < seconds; };

  constexpr int kClients = 16;
  std::atomic<int> served{0}, failures{0};
  std::vector<std::vector<double>> latency_ms(kClients);
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      RovioClientOptions o;
      o.address = {"127.0.0.1", port};
      o.timeout_s = 10.0;
      o.tries = 1;  // every request must succeed the first time
      RovioClient client(o);
      for (int i = 0; running() && i < 1'000'000; ++i) {
        const Clock::time_point sent = Clock::now();
        try {
          bool correct = true;
          if (i % 50 == c) {
            correct = client.Snapshot().cols == 176;
          } else if (i % 10 == 3) {
            client.ManualDrive(DriveCode::kStop, 5);
          } else {
            correct = client.GetReport().resolution == 0;
          }
          latency_ms[c].push_back(SecondsSince(sent) * 1000.0);
          if (correct) {
            ++served;
          } else {
            ++failures;
            ADD_FAILURE() << "wrong reply";
          }
        } catch (const std::exception& e) {
          ++failures;
          ADD_FAILURE() << e.what();
        }
      }
    });
  }

  // 32 slow connections: reopened whenever the server cuts one, each cut timed.
  std::vector<double> held_s[3];  // by kind: half a request line, dripped headers, silent
  std::atomic<int> slow_opened{0};
  threads.emplace_back([&] {
    struct Slow {
      int fd = -1;
      int kind = 0;
      Clock::time_point opened;
    };
    std::vector<Slow> slow(32);
    const auto open = [&](Slow& s) {
      s.fd = Connect(port);
      s.opened = Clock::now();
      ++slow_opened;
      if (s.fd < 0) return;
      const std::string start_bytes = s.kind == 0 ? "GET /rev.cgi?Cmd=nav&act" : s.kind == 1 ? "GET /rev.cgi?Cmd=nav&action=1 HTTP/1.1\r\nX-Slow: " : "";
      (void)!send(s.fd, start_bytes.data(), start_bytes.size(), MSG_NOSIGNAL);
    };
    for (size_t i = 0; i < slow.size(); ++i) {
      slow[i].kind = static_cast<int>(i % 3);
      open(slow[i]);
    }
    Clock::time_point last_drip = Clock::now();
    while (running()) {
      // A cut is seen within 50 ms: the server closes (or answers 400) and the socket turns readable.
      std::vector<pollfd> fds;
      for (const Slow& s : slow) fds.push_back({s.fd, POLLIN, 0});
      poll(fds.data(), fds.size(), 50);
      const bool drip = SecondsSince(last_drip) >= 0.4;
      if (drip) last_drip = Clock::now();
      for (size_t i = 0; i < slow.size(); ++i) {
        Slow& s = slow[i];
        bool cut = s.fd < 0 || (fds[i].revents & (POLLIN | POLLHUP | POLLERR)) != 0;
        if (!cut && drip && s.kind != 2 && send(s.fd, "a", 1, MSG_NOSIGNAL | MSG_DONTWAIT) < 0) cut = true;
        if (!cut) continue;
        held_s[s.kind].push_back(SecondsSince(s.opened));
        if (s.fd >= 0) close(s.fd);
        open(s);
      }
    }
    for (Slow& s : slow) {
      if (s.fd >= 0) close(s.fd);
    }
  });

  // Requests of 1 MB, one after another: a request line, headers, a body.
  std::atomic<int> huge_sent{0}, huge_answered{0};
  threads.emplace_back([&] {
    const std::string mb(1 << 20, 'a');
    std::string headers;
    for (int i = 0; i < 128; ++i) headers += "X-Big-" + std::to_string(i) + ": " + std::string(8000, 'b') + "\r\n";
    const std::string requests[3] = {
        "GET /rev.cgi?Cmd=nav&action=1&x=" + mb + " HTTP/1.1\r\n\r\n",
        "GET /rev.cgi?Cmd=nav&action=1 HTTP/1.1\r\n" + headers + "\r\n",
        "POST /rev.cgi HTTP/1.1\r\nContent-Type: application/x-www-form-urlencoded\r\nContent-Length: " +
            std::to_string(mb.size()) + "\r\n\r\nCmd=nav&action=1&x=" + mb.substr(19)};
    for (int i = 0; running() && i < 100'000; ++i) {
      const int fd = Connect(port);
      if (fd < 0) continue;
      const std::string& bytes = requests[i % 3];
      for (size_t at = 0; at < bytes.size();) {
        const ssize_t n = send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
        if (n <= 0) break;
        at += static_cast<size_t>(n);
      }
      ++huge_sent;
      char reply[512];
      if (recv(fd, reply, sizeof(reply), 0) > 0 && std::string(reply, 5) == "HTTP/") ++huge_answered;
      close(fd);
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
  });
  for (std::thread& t : threads) t.join();
  const long rss_after = ResidentKiB();

  std::vector<double> all;
  for (const std::vector<double>& l : latency_ms) all.insert(all.end(), l.begin(), l.end());
  const char* kinds[3] = {"half request line", "dripped headers", "silent"};
  std::printf("[measured] %d clients for %.0f s: %d requests served, %d errors; latency p50 %.1f ms, p90 %.1f ms, "
              "p99 %.1f ms, max %.1f ms\n",
              kClients, seconds, served.load(), failures.load(), Percentile(all, 50), Percentile(all, 90),
              Percentile(all, 99), Percentile(all, 100));
  for (int k = 0; k < 3; ++k) {
    std::printf("[measured] slow connections (%s): %zu cut, held p50 %.2f s, max %.2f s\n", kinds[k],
                held_s[k].size(), Percentile(held_s[k], 50), Percentile(held_s[k], 100));
  }
  std::printf("[measured] 1 MB requests: %d sent, %d answered with an HTTP status (the rest cut)\n", huge_sent.load(),
              huge_answered.load());
  std::printf("[measured] VmRSS before %ld KiB, after %ld KiB (%+ld KiB)\n", rss_before, rss_after,
              rss_after - rss_before);

  EXPECT_EQ(failures, 0);
  EXPECT_GT(served, 50 * seconds);  // thousands in a minute, even on a loaded machine
  EXPECT_LT(Percentile(all, 99), 2000.0);
  // Every slow connection was cut within the budget: silent ones at the
  // keep-alive wait (1 s), the others at kMaxSimRequestSeconds (plus scheduling on a loaded machine).
  for (int k = 0; k < 3; ++k) {
    EXPECT_GT(held_s[k].size(), 0u) << kinds[k];
    EXPECT_LT(Percentile(held_s[k], 100), kMaxSimRequestSeconds + 1.5) << kinds[k];
  }
  EXPECT_GT(huge_sent, 10);
  EXPECT_LT(rss_after - rss_before, 64 * 1024);  // bounded: under 64 MB of growth
  // Still the robot it was.
  RovioClientOptions o;
  o.address = {"127.0.0.1", port};
  RovioClient client(o);
  EXPECT_EQ(client.GetReport().resolution, 0);
}

// A raw TCP server on 127.0.0.1 for the client's side: reads each request's
// head (up to 1 s), then runs `serve` on the socket; bounded by `stop`.
class RawServer {
 public:
  explicit RawServer(std::function<void(int, const std::atomic<bool>&)> serve) : serve_(std::move(serve)) {
    listener_ = socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in addr{};
    addr.sin_family = AF_INET;
    addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    bind(listener_, reinterpret_cast<sockaddr*>(&addr), sizeof(addr));
    listen(listener_, 8);
    socklen_t length = sizeof(addr);
    getsockname(listener_, reinterpret_cast<sockaddr*>(&addr), &length);
    port_ = ntohs(addr.sin_port);
    thread_ = std::thread([this] {
      while (!stop_) {
        pollfd fd{listener_, POLLIN, 0};
        if (poll(&fd, 1, 50) <= 0) continue;
        const int client = accept(listener_, nullptr, nullptr);
        if (client < 0) continue;
        timeval timeout{1, 0};
        setsockopt(client, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof(timeout));
        setsockopt(client, SOL_SOCKET, SO_SNDTIMEO, &timeout, sizeof(timeout));
        std::string head;
        char buffer[1024];
        while (head.find("\r\n\r\n") == std::string::npos && head.size() < 65536) {
          const ssize_t n = recv(client, buffer, sizeof(buffer), 0);
          if (n <= 0) break;
          head.append(buffer, static_cast<size_t>(n));
        }
        serve_(client, stop_);
        close(client);
      }
    });
  }
  ~RawServer() {
    stop_ = true;
    thread_.join();
    close(listener_);
  }
  int port() const { return port_; }

 private:
  std::function<void(int, const std::atomic<bool>&)> serve_;
  int listener_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

// Sends `bytes`, false once the peer is gone.
bool SendAll(int fd, const std::string& bytes) {
  for (size_t at = 0; at < bytes.size();) {
    const ssize_t n = send(fd, bytes.data() + at, bytes.size() - at, MSG_NOSIGNAL);
    if (n <= 0) return false;
    at += static_cast<size_t>(n);
  }
  return true;
}

// Sends `bytes` one at a time, `interval_ms` apart, for at most 10 s.
void Drip(int fd, const std::string& bytes, int interval_ms, const std::atomic<bool>& stop) {
  const Clock::time_point start = Clock::now();
  for (size_t i = 0; !stop && SecondsSince(start) < 10.0; ++i) {
    if (!SendAll(fd, std::string(1, bytes[i % bytes.size()]))) return;
    std::this_thread::sleep_for(std::chrono::milliseconds(interval_ms));
  }
}

struct ClientOutcome {
  RovioError::Kind kind = RovioError::Kind::kConnection;
  std::string message;
  double seconds = 0.0;
};

// GetReport (or a snapshot) against `server` with a 1 s timeout and one try.
ClientOutcome TryClient(const RawServer& server, bool snapshot = false) {
  RovioClientOptions o;
  o.address = {"127.0.0.1", server.port()};
  o.timeout_s = 1.0;
  o.tries = 1;
  RovioClient client(o);
  ClientOutcome out;
  const Clock::time_point start = Clock::now();
  try {
    if (snapshot) {
      client.Snapshot();
    } else {
      client.GetReport();
    }
    ADD_FAILURE() << "no RovioError";
  } catch (const RovioError& e) {
    out.kind = e.kind();
    out.message = e.what();
  }
  out.seconds = SecondsSince(start);
  std::cout << "[client] " << out.message << " (" << out.seconds << " s)\n";
  return out;
}

TEST(RovioClientLimits, RepliesTooLargeNeverEndingOrDrippingStopWithinTheTimeout) {
  const long rss_before = ResidentKiB();
  const std::string big(2 << 20, 'x');
  const std::string limit = std::to_string(kMaxRovioReplyBytes);
  {  // 2 MB with its length announced
    RawServer server([&](int fd, const std::atomic<bool>&) {
      SendAll(fd, "HTTP/1.1 200 OK\r\nContent-Type: text/plain\r\nContent-Length: " + std::to_string(big.size()) +
                      "\r\n\r\n" + big);
    });
    const ClientOutcome r = TryClient(server);
    EXPECT_EQ(r.kind, RovioError::Kind::kBadReply);
    EXPECT_NE(r.message.find(limit), std::string::npos) << r.message;
    EXPECT_LT(r.seconds, 2.5);
  }
  {  // a 2 MB JPEG without a length, the connection closed after it
    RawServer server([&](int fd, const std::atomic<bool>&) {
      SendAll(fd, "HTTP/1.0 200 OK\r\nContent-Type: image/jpeg\r\nConnection: close\r\n\r\n\xFF\xD8" + big);
    });
    const ClientOutcome r = TryClient(server, true);
    EXPECT_EQ(r.kind, RovioError::Kind::kBadReply);
    EXPECT_NE(r.message.find(limit), std::string::npos) << r.message;
  }
  {  // a chunked reply that never ends, as fast as the socket takes it
    RawServer server([&](int fd, const std::atomic<bool>& stop) {
      if (!SendAll(fd, "HTTP/1.1 200 OK\r\nContent-Type: text/plain\r\nTransfer-Encoding: chunked\r\n\r\n")) return;
      const std::string chunk = "10000\r\n" + std::string(0x10000, 'y') + "\r\n";
      const Clock::time_point start = Clock::now();
      while (!stop && SecondsSince(start) < 10.0 && SendAll(fd, chunk)) {
      }
    });
    const ClientOutcome r = TryClient(server);
    EXPECT_EQ(r.kind, RovioError::Kind::kBadReply);
    EXPECT_NE(r.message.find(limit), std::string::npos) << r.message;
    EXPECT_LT(r.seconds, 2.5);
  }
  // Each stops within twice the 1 s timeout (the whole try's limit), most at once.
  {  // a body dripped a byte every 100 ms (each read well within the 1 s timeout)
    RawServer server([&](int fd, const std::atomic<bool>& stop) {
      if (!SendAll(fd, "HTTP/1.1 200 OK\r\nContent-Type: text/plain\r\nContent-Length: 100000\r\n\r\n")) return;
      Drip(fd, "Cmd = nav\n", 100, stop);
    });
    const ClientOutcome r = TryClient(server);
    EXPECT_EQ(r.kind, RovioError::Kind::kTimeout);
    EXPECT_NE(r.message.find("timed out: no complete reply within 2 s"), std::string::npos) << r.message;
    EXPECT_LT(r.seconds, 2.5);
  }
  {  // the status line and headers dripped, never finished
    RawServer server([&](int fd, const std::atomic<bool>& stop) { Drip(fd, "HTTP/1.1 200 OK\r\nX: ", 100, stop); });
    const ClientOutcome r = TryClient(server);
    EXPECT_EQ(r.kind, RovioError::Kind::kTimeout);
    EXPECT_LT(r.seconds, 2.5);
  }
  const long rss_after = ResidentKiB();
  std::printf("[measured] client against bad replies: VmRSS before %ld KiB, after %ld KiB\n", rss_before, rss_after);
  EXPECT_LT(rss_after - rss_before, 32 * 1024);
}

}  // namespace
}  // namespace rovio
