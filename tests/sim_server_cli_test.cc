// `rovio sim-server`: it prints the port it listens on (127.0.0.1 only), serves
// the Rovio API, writes its truth log and stops cleanly on SIGTERM and SIGINT;
// bad options are one line on stderr and exit 2.

#include <fcntl.h>
#include <gtest/gtest.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <string>
#include <thread>

#include "robot/rovio_client.h"
#include "tests/command_line_util.h"

namespace rovio {
namespace {

// A `rovio sim-server` child process: its stdout's first line, its exit status.
class ServerProcess {
 public:
  ServerProcess(const std::filesystem::path& rovio, const std::vector<std::string>& args,
                const std::filesystem::path& stderr_file) {
    int out[2];
    if (pipe(out) != 0) return;
    pid_ = fork();
    if (pid_ == 0) {
      dup2(out[1], 1);
      const int err = open(stderr_file.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      dup2(err, 2);
      close(out[0]);
      std::vector<char*> argv;
      std::vector<std::string> all = {rovio.string()};
      all.insert(all.end(), args.begin(), args.end());
      for (std::string& a : all) argv.push_back(a.data());
      argv.push_back(nullptr);
      execv(argv[0], argv.data());
      _exit(127);
    }
    close(out[1]);
    stdout_ = out[0];
  }
  ~ServerProcess() {
    if (pid_ > 0 && !exited_) {
      kill(pid_, SIGKILL);  // only our own child, by its pid
      waitpid(pid_, nullptr, 0);
    }
    if (stdout_ >= 0) close(stdout_);
  }

  // The first stdout line, waiting at most `seconds`; "" on timeout or EOF.
  std::string FirstLine(double seconds) {
    std::string line;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
    while (std::chrono::steady_clock::now() < deadline) {
      pollfd p{stdout_, POLLIN, 0};
      if (poll(&p, 1, 100) <= 0) continue;
      char c = 0;
      if (read(stdout_, &c, 1) != 1) break;
      if (c == '\n') return line;
      line += c;
    }
    return "";
  }

  // The exit code after `signal`, waiting at most `seconds` (-1: still running or killed).
  int Signal(int signal, double seconds) {
    kill(pid_, signal);
    for (int i = 0; i < seconds * 20; ++i) {
      int status = 0;
      if (waitpid(pid_, &status, WNOHANG) == pid_) {
        exited_ = true;
        return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return -1;
  }

 private:
  pid_t pid_ = -1;
  int stdout_ = -1;
  bool exited_ = false;
};

class SimServerCli : public CommandLineTest {
 protected:
  SimServerCli() : CommandLineTest("sim_server_cli") {}

  int PortOf(const std::string& line) {
    const std::string prefix = "listening on http://127.0.0.1:";
    EXPECT_EQ(line.rfind(prefix, 0), 0u) << line;
    return line.rfind(prefix, 0) == 0 ? std::stoi(line.substr(prefix.size())) : 0;
  }
};

TEST_F(SimServerCli, ServesUntilSigterm) {
  const std::filesystem::path log = dir_ / "truth.jsonl";
  ServerProcess server(rovio_, {"sim-server", "--world", "range", "--port", "0", "--seed", "3", "--truth-log",
                                log.string()},
                       dir_ / "stderr.txt");
  const int port = PortOf(server.FirstLine(60));
  ASSERT_GT(port, 0);
  RovioClientOptions o;
  o.address = {"127.0.0.1", port};
  RovioClient client(o);
  EXPECT_EQ(client.GetReport().resolution, 2);
  EXPECT_EQ(client.Snapshot().cols, 352);
  client.Turn20(true);
  EXPECT_EQ(server.Signal(SIGTERM, 10), 0);
  EXPECT_EQ(LineCount(ReadText(log)), 1u);
  const std::string err = ReadText(dir_ / "stderr.txt");
  EXPECT_TRUE(Contains(err, "sim-server: GET /rev.cgi -> 200")) << err;
  EXPECT_TRUE(Contains(err, "SIGTERM, stopping")) << err;
}

TEST_F(SimServerCli, StopsOnSigintAndChecksCredentials) {
  ServerProcess server(rovio_, {"sim-server", "--world", "range", "--port", "0", "--user", "admin", "--password",
                                "pw-123", "--quiet"},
                       dir_ / "stderr.txt");
  const int port = PortOf(server.FirstLine(60));
  ASSERT_GT(port, 0);
  RovioClientOptions o;
  o.address = {"127.0.0.1", port};
  EXPECT_THROW(RovioClient(o).GetReport(), RovioError);
  o.user = "admin";
  o.password = "pw-123";
  EXPECT_EQ(RovioClient(o).GetReport().fields.at("user_check"), "1");
  EXPECT_EQ(server.Signal(SIGINT, 10), 0);
  EXPECT_EQ(ReadText(dir_ / "stderr.txt"), "");  // --quiet
}

TEST_F(SimServerCli, HelpAndBadOptions) {
  const CommandResult help = Run("sim-server --help");
  EXPECT_EQ(help.code, 0);
  for (const char* option : {"--world", "--robot", "--port", "--seed", "--user", "--password", "--turn-error-deg",
                             "--loss", "--latency-ms", "--truth-log", "--quiet"}) {
    EXPECT_TRUE(Contains(help.out, option)) << option;
  }
  EXPECT_TRUE(Contains(RunBadInput("sim-server --loss 2").err, "--loss"));
  EXPECT_TRUE(Contains(RunBadInput("sim-server --world no-such-world.json --port 0").err, "no-such-world.json"));
  EXPECT_TRUE(Contains(RunBadInput("sim-server --user admin --port 0 --world range").err, "--password"));
  EXPECT_TRUE(Contains(RunBadInput("sim-server --world range --port 0 --truth-log /no/such/dir/t.jsonl").err,
                       "/no/such/dir/t.jsonl"));
}

}  // namespace
}  // namespace rovio
