#pragma once

// Opening a page in a real browser from a test: Debian's chromium, headless,
// with a fresh profile, a screenshot, and two detectors.
//
//   BrowserCheck check = OpenInHeadlessChromium(dir / "report.html", dir / "shot.png");
//   if (!check.ran) GTEST_SKIP() << check.skip_reason;
//   ASSERT_TRUE(check.failure.empty()) << check.failure;
//   EXPECT_EQ(check.network_requests, 0) << JoinLines(check.requests);
//   EXPECT_TRUE(check.console_errors.empty()) << JoinLines(check.console_errors);
//   EXPECT_GE(check.non_background_fraction, 0.02);
//
// Requests: chromium runs with --proxy-server=127.0.0.1:PORT and
// --proxy-bypass-list="<-loopback>", PORT being a TCP listener this helper
// opens on 127.0.0.1 (in a thread that lives at most as long as chromium may
// run). Every http(s) request of the page, loopback included, then connects to
// the listener, which reads the request line ("GET http://host/x HTTP/1.1" or
// "CONNECT host:443 HTTP/1.1") and closes the connection. Chromium's own
// services talk to a few fixed Google hosts whatever the flags say (sign-in's
// ListAccounts on accounts.google.com, the component updater on
// update.googleapis.com, network time on clients2.google.com); connections to
// exactly those hosts are kept in `requests` but not counted as the page's.
//
// Console errors: with --enable-logging=stderr chromium prints each console
// message of the page (any level, uncaught exceptions included) to stderr as
//   [PID:TID:MMDD/HHMMSS.US:INFO:CONSOLE:LINE] "MESSAGE", source: URL (LINE)
// (older builds: "INFO:CONSOLE(LINE)]"). Those lines, and any line with
// "Uncaught", are `console_errors`. A report has no script, so any console
// message at all is a fault.
//
// Only ever 127.0.0.1 is addressed. Chromium is killed (its whole process
// group) after 60 s. ROVIO_CHROMIUM overrides /usr/bin/chromium.

#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cctype>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>

extern char** environ;

namespace rovio {

struct BrowserCheck {
  bool ran = false;         // chromium was found and started
  std::string skip_reason;  // why not, when !ran
  std::string failure;      // set when it ran but timed out or wrote no screenshot
  int network_requests = 0;               // proxy connections from the page
  std::vector<std::string> requests;      // the request line of every proxy connection, chromium's own too
  std::vector<std::string> console_errors;  // chromium's stderr lines with the page's console messages
  double non_background_fraction = 0.0;   // share of screenshot pixels unlike its most common colour
  std::string screenshot_path;
  std::string browser_stderr;             // all of it, for a failure message
};

inline std::string JoinLines(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& line : lines) s += line + "\n";
  return s;
}

namespace browser_internal {

constexpr double kBrowserTimeoutS = 60.0;

// A TCP listener on 127.0.0.1:<free port> that, in its own thread, accepts
// connections and keeps the first line each one sends, until Stop() or its
// lifetime ends.
class RequestRecorder {
 public:
  explicit RequestRecorder(double lifetime_s) {
    fd_ = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_in address{};
    address.sin_family = AF_INET;
    address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    address.sin_port = 0;
    socklen_t length = sizeof(address);
    if (fd_ < 0 || ::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof(address)) != 0 ||
        ::listen(fd_, 64) != 0 || ::getsockname(fd_, reinterpret_cast<sockaddr*>(&address), &length) != 0) {
      return;
    }
    port_ = ntohs(address.sin_port);
    const auto deadline = std::chrono::steady_clock::now() +
                          std::chrono::milliseconds(static_cast<long>(lifetime_s * 1000.0));
    thread_ = std::thread([this, deadline] { Serve(deadline); });
  }
  ~RequestRecorder() {
    Stop();
    if (fd_ >= 0) ::close(fd_);
  }
  RequestRecorder(const RequestRecorder&) = delete;
  RequestRecorder& operator=(const RequestRecorder&) = delete;

  int port() const { return port_; }  // 0: no listener

  void Stop() {
    stop_ = true;
    if (thread_.joinable()) thread_.join();
  }

  std::vector<std::string> lines() {
    std::lock_guard<std::mutex> lock(mutex_);
    return lines_;
  }

 private:
  void Serve(std::chrono::steady_clock::time_point deadline) {
    while (!stop_ && std::chrono::steady_clock::now() < deadline) {
      pollfd listening{fd_, POLLIN, 0};
      if (::poll(&listening, 1, 50) <= 0) continue;
      const int connection = ::accept4(fd_, nullptr, nullptr, SOCK_CLOEXEC);
      if (connection < 0) continue;
      const std::string line = FirstLine(connection);
      ::close(connection);
      std::lock_guard<std::mutex> lock(mutex_);
      lines_.push_back(line.empty() ? "(connection without a request line)" : line);
    }
  }

  // The first line the peer sends, waiting at most 2 s for it.
  static std::string FirstLine(int connection) {
    std::string text;
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(2);
    while (text.find('\n') == std::string::npos && text.size() < 4096 &&
           std::chrono::steady_clock::now() < deadline) {
      pollfd readable{connection, POLLIN, 0};
      if (::poll(&readable, 1, 50) <= 0) continue;
      char buffer[1024];
      const ssize_t n = ::recv(connection, buffer, sizeof(buffer), 0);
      if (n <= 0) break;
      text.append(buffer, n);
    }
    const size_t end = text.find_first_of("\r\n");
    return end == std::string::npos ? text : text.substr(0, end);
  }

  int fd_ = -1;
  int port_ = 0;
  std::atomic<bool> stop_{false};
  std::thread thread_;
  std::mutex mutex_;
  std::vector<std::string> lines_;
};

// The host a proxy request line names: "CONNECT h:443 ..." or "GET http://h/x ...".
inline std::string RequestHost(const std::string& line) {
  static const std::regex kConnect(R"(^CONNECT ([^: ]+)(:\d+)? .*)");
  static const std::regex kAbsolute(R"(^[A-Z]+ [a-z]+://([^/:? ]+).*)");
  std::smatch match;
  if (std::regex_match(line, match, kConnect) || std::regex_match(line, match, kAbsolute)) return match[1];
  return "";
}

// Hosts chromium's own services call by themselves (never a page's).
inline bool IsChromiumServiceHost(const std::string& host) {
  static const std::set<std::string> kHosts = {
      "accounts.google.com",   "update.googleapis.com",        "clients2.google.com",
      "clientservices.googleapis.com", "safebrowsing.googleapis.com", "optimizationguide-pa.googleapis.com",
      "content-autofill.googleapis.com", "redirector.gvt1.com", "edgedl.me.gvt1.com"};
  return kHosts.count(host) > 0;
}

inline std::vector<std::string> ConsoleLines(const std::string& stderr_text) {
  static const std::regex kConsole(R"(:CONSOLE[:(]\d+\)?\])");
  std::vector<std::string> lines;
  std::istringstream in(stderr_text);
  std::string line;
  while (std::getline(in, line)) {
    if (std::regex_search(line, kConsole) || line.find("Uncaught") != std::string::npos) lines.push_back(line);
  }
  return lines;
}

// Share of pixels whose colour differs from the image's most common one; -1
// when the file is not an image.
inline double NonBackgroundFraction(const std::filesystem::path& png) {
  const cv::Mat image = cv::imread(png.string(), cv::IMREAD_COLOR);
  if (image.empty()) return -1.0;
  std::map<uint32_t, size_t> counts;
  for (int r = 0; r < image.rows; ++r) {
    const cv::Vec3b* row = image.ptr<cv::Vec3b>(r);
    for (int c = 0; c < image.cols; ++c) ++counts[(row[c][0] << 16) | (row[c][1] << 8) | row[c][2]];
  }
  size_t most = 0;
  for (const auto& [colour, count] : counts) most = std::max(most, count);
  return 1.0 - static_cast<double>(most) / static_cast<double>(image.total());
}

inline std::string ReadAll(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// file:///... with everything but unreserved characters and "/" percent-encoded.
inline std::string FileUrl(const std::filesystem::path& file) {
  static const char kHex[] = "0123456789ABCDEF";
  std::string url = "file://";
  for (const unsigned char c : std::filesystem::absolute(file).string()) {
    if (std::isalnum(c) || c == '/' || c == '-' || c == '_' || c == '.' || c == '~') {
      url += static_cast<char>(c);
    } else {
      url += '%';
      url += kHex[c >> 4];
      url += kHex[c & 15];
    }
  }
  return url;
}

// Runs chromium with `args`, stdout and stderr into `log`, in its own process
// group; kills the group when it is done or after `timeout_s`. Returns false on a timeout.
inline bool RunBrowser(const std::string& executable, const std::vector<std::string>& args,
                       const std::filesystem::path& log, double timeout_s, std::string* start_error) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);
  std::vector<char*> argv{const_cast<char*>(executable.c_str())};
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);
  pid_t pid = -1;
  const int error = ::posix_spawn(&pid, executable.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (error != 0) {
    *start_error = "cannot start " + executable + ": " + std::strerror(error);
    return true;
  }
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool finished = false;
  while (!finished && std::chrono::steady_clock::now() < deadline) {
    // WNOWAIT: not reaped yet, so the process group still exists for the kill below.
    siginfo_t info{};
    finished = ::waitid(P_PID, pid, &info, WEXITED | WNOHANG | WNOWAIT) == 0 && info.si_pid == pid;
    if (!finished) std::this_thread::sleep_for(std::chrono::milliseconds(50));
  }
  // Its renderer, GPU and zygote processes share the group: none outlives the check.
  ::kill(-pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return finished;
}

}  // namespace browser_internal

// The browser: /usr/bin/chromium unless ROVIO_CHROMIUM says otherwise.
inline std::string ChromiumExecutable() {
  const char* override_path = std::getenv("ROVIO_CHROMIUM");
  return override_path != nullptr && *override_path ? override_path : "/usr/bin/chromium";
}

inline bool ChromiumAvailable() { return ::access(ChromiumExecutable().c_str(), X_OK) == 0; }

// Opens `html` (a file) in headless chromium, saves a 1200x900 screenshot to
// `screenshot_png` and reports what the page did (see the top of this file).
inline BrowserCheck OpenInHeadlessChromium(const std::filesystem::path& html,
                                           const std::filesystem::path& screenshot_png) {
  using namespace browser_internal;
  BrowserCheck check;
  const std::string executable = ChromiumExecutable();
  if (!ChromiumAvailable()) {
    check.skip_reason = executable + " not found (apt-get install chromium; scripts/setup.sh installs it)";
    return check;
  }
  // A fresh profile beside the screenshot, removed afterwards.
  const std::filesystem::path profile = screenshot_png.parent_path() / (screenshot_png.stem().string() + ".profile");
  const std::filesystem::path log = screenshot_png.parent_path() / (screenshot_png.stem().string() + ".stderr.txt");
  std::error_code ignored;
  std::filesystem::remove_all(profile, ignored);
  std::filesystem::create_directories(profile, ignored);
  std::filesystem::remove(screenshot_png, ignored);

  RequestRecorder recorder(kBrowserTimeoutS + 5.0);
  if (recorder.port() == 0) {
    check.skip_reason = "cannot listen on 127.0.0.1";
    return check;
  }
  const std::vector<std::string> args = {
      "--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
      "--disable-background-networking", "--disable-component-update", "--disable-sync",
      "--user-data-dir=" + profile.string(), "--window-size=1200,900", "--screenshot=" + screenshot_png.string(),
      "--enable-logging=stderr", "--v=0", "--proxy-server=127.0.0.1:" + std::to_string(recorder.port()),
      "--proxy-bypass-list=<-loopback>", FileUrl(html)};
  std::string start_error;
  const bool finished = RunBrowser(executable, args, log, kBrowserTimeoutS, &start_error);
  recorder.Stop();
  if (!start_error.empty()) {
    check.skip_reason = start_error;
    return check;
  }
  check.ran = true;
  check.browser_stderr = ReadAll(log);
  check.requests = recorder.lines();
  for (const std::string& line : check.requests) {
    if (!IsChromiumServiceHost(RequestHost(line))) ++check.network_requests;
  }
  check.console_errors = ConsoleLines(check.browser_stderr);
  check.screenshot_path = screenshot_png.string();
  check.non_background_fraction = NonBackgroundFraction(screenshot_png);
  if (!finished) {
    check.failure = "chromium timed out after 60 s";
  } else if (check.non_background_fraction < 0.0) {
    check.failure = "chromium wrote no screenshot " + screenshot_png.string();
  }
  std::filesystem::remove_all(profile, ignored);
  std::filesystem::remove(log, ignored);
  return check;
}

}  // namespace rovio
