// The simulated Rovio under load and abuse: 8 concurrent clients x 500 requests,
// 1,000 malformed requests (raw bytes and bad parameters), all on 127.0.0.1;
// it keeps answering correctly and its memory stays bounded.

#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <sys/time.h>
#include <unistd.h>

#include <atomic>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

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

}  // namespace
}  // namespace rovio
