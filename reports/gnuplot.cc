#include "reports/gnuplot.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>

extern char** environ;

namespace rovio {
namespace {

// ---------------------------------------------------------------- the child

struct ProcessResult {
  int exit_status = -1;  // -1: killed by a signal
  std::string stderr_text;
};

// Closes a file descriptor when it goes out of scope.
class FdGuard {
 public:
  explicit FdGuard(int fd = -1) : fd_(fd) {}
  ~FdGuard() { Close(); }
  FdGuard(const FdGuard&) = delete;
  FdGuard& operator=(const FdGuard&) = delete;
  int get() const { return fd_; }
  void Close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 private:
  int fd_;
};

// A mkdtemp folder, removed with its contents when it goes out of scope.
class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "rovio-gnuplot-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      throw GnuplotError("gnuplot: cannot create a temporary folder: " + std::string(std::strerror(errno)));
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

std::string FormatSeconds(double seconds) {
  char text[32];
  std::snprintf(text, sizeof(text), "%g", seconds);
  return text;
}

std::string ResolveExecutable(const GnuplotOptions& options) {
  const char* override_path = std::getenv("ROVIO_GNUPLOT");
  return (override_path != nullptr && *override_path != '\0') ? override_path : options.executable;
}

std::string NotFoundMessage(const std::string& executable) {
  if (executable == "gnuplot") return "gnuplot: not found (install gnuplot-nox)";
  return "gnuplot: " + executable + " not found (install gnuplot-nox)";
}

void SetNonBlocking(int fd) { ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK); }

// Starts `executable` in its own process group with stdin on `stdin_fd`,
// stderr on `stderr_fd` and stdout discarded. Returns the pid.
pid_t SpawnChild(const std::string& executable, const std::vector<std::string>& args, int stdin_fd,
                 int stderr_fd) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, stdin_fd, STDIN_FILENO);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, "/dev/null", O_WRONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, stderr_fd, STDERR_FILENO);
  posix_spawnattr_t attributes;
  posix_spawnattr_init(&attributes);
  // Its own process group, so that a timeout kills whatever it started too.
  posix_spawnattr_setpgroup(&attributes, 0);
  posix_spawnattr_setflags(&attributes, POSIX_SPAWN_SETPGROUP);

  std::vector<char*> argv;
  argv.push_back(const_cast<char*>(executable.c_str()));
  for (const std::string& arg : args) argv.push_back(const_cast<char*>(arg.c_str()));
  argv.push_back(nullptr);

  pid_t pid = -1;
  const int error = ::posix_spawnp(&pid, executable.c_str(), &actions, &attributes, argv.data(), environ);
  posix_spawnattr_destroy(&attributes);
  posix_spawn_file_actions_destroy(&actions);
  if (error == ENOENT || error == EACCES || error == ENOTDIR) throw GnuplotError(NotFoundMessage(executable));
  if (error != 0) throw GnuplotError("gnuplot: cannot start " + executable + ": " + std::strerror(error));
  return pid;
}

void KillAndReap(pid_t pid) {
  ::kill(-pid, SIGKILL);
  ::kill(pid, SIGKILL);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
}

// Runs the executable with `input` on its stdin and collects its stderr, for
// at most `timeout_s` seconds. stdin is a socket, not a pipe, so that writing
// to a child that has already quit gives EPIPE instead of killing us with
// SIGPIPE (send with MSG_NOSIGNAL).
ProcessResult RunProcess(const std::string& executable, const std::vector<std::string>& args,
                         const std::string& input, double timeout_s) {
  int stdin_pair[2];
  int stderr_pipe[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, stdin_pair) != 0) {
    throw GnuplotError("gnuplot: cannot create a socket: " + std::string(std::strerror(errno)));
  }
  FdGuard stdin_write(stdin_pair[0]), stdin_read(stdin_pair[1]);
  if (::pipe2(stderr_pipe, O_CLOEXEC) != 0) {
    throw GnuplotError("gnuplot: cannot create a pipe: " + std::string(std::strerror(errno)));
  }
  FdGuard stderr_read(stderr_pipe[0]), stderr_write(stderr_pipe[1]);

  const pid_t pid = SpawnChild(executable, args, stdin_read.get(), stderr_write.get());
  stdin_read.Close();
  stderr_write.Close();
  SetNonBlocking(stdin_write.get());
  SetNonBlocking(stderr_read.get());

  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  ProcessResult result;
  size_t written = 0;
  bool stderr_open = true;
  if (input.empty()) ::shutdown(stdin_write.get(), SHUT_WR);
  for (;;) {
    int status = 0;
    const pid_t done = ::waitpid(pid, &status, WNOHANG);
    if (done == pid) {
      result.exit_status = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
      break;
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      KillAndReap(pid);
      throw GnuplotError("gnuplot: timed out after " + FormatSeconds(timeout_s) + " s");
    }
    const bool writing = written < input.size();
    pollfd fds[2] = {{stderr_open ? stderr_read.get() : -1, POLLIN, 0}, {writing ? stdin_write.get() : -1, POLLOUT, 0}};
    ::poll(fds, 2, 20);  // short, so that the child's end and the deadline are noticed soon
    if (stderr_open) {
      char buffer[4096];
      const ssize_t n = ::read(stderr_read.get(), buffer, sizeof(buffer));
      if (n > 0) result.stderr_text.append(buffer, n);
      if (n == 0) stderr_open = false;
    }
    if (writing) {
      const ssize_t n = ::send(stdin_write.get(), input.data() + written, input.size() - written, MSG_NOSIGNAL);
      if (n > 0) written += n;
      // EPIPE: it quit early, and its stderr says why.
      if (n < 0 && errno != EAGAIN && errno != EINTR) written = input.size();
      if (written == input.size()) ::shutdown(stdin_write.get(), SHUT_WR);
    }
  }
  // What it wrote just before quitting.
  char buffer[4096];
  ssize_t n;
  while (stderr_open && (n = ::read(stderr_read.get(), buffer, sizeof(buffer))) > 0) {
    result.stderr_text.append(buffer, n);
  }
  return result;
}

// gnuplot's error report is "gnuplot> COMMAND", a caret line, then
// "line N: MESSAGE" (N is 0 on stdin). One line: "MESSAGE (in: COMMAND)".
std::string OneLineError(const std::string& stderr_text) {
  std::istringstream lines(stderr_text);
  std::string line, command, first;
  static const std::regex kMessage(R"(^\s*(?:"[^"]*"\s*,\s*)?line \d+:\s*(.*)$)");
  while (std::getline(lines, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.rfind("gnuplot> ", 0) == 0) command = line.substr(9);
    std::smatch match;
    // Warnings ("line 0: warning: ...") come before the error that stopped it.
    if (std::regex_match(line, match, kMessage) && match[1].str().rfind("warning:", 0) != 0) {
      std::string message = match[1].str();
      if (!command.empty()) message += " (in: " + command + ")";
      return message;
    }
    if (first.empty() && line.find_first_not_of(" \t^") != std::string::npos) first = line;
  }
  return first.empty() ? "failed without a message" : first;
}

std::string ReadWholeFile(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Runs `script` after the terminal and output lines; returns the output file's bytes.
std::string RenderWith(const std::string& terminal, const std::string& file_name, const std::string& script,
                       const GnuplotOptions& options) {
  TempDir dir;
  const std::filesystem::path output = dir.path() / file_name;
  const std::string full_script = terminal + "\nset output " + GnuplotQuote(output.string()) + "\n" + script +
                                  "\nset output\n";
  // -d: no initialisation files (~/.gnuplot, gnuplotrc), so the user's settings cannot change the bytes.
  const std::string executable = ResolveExecutable(options);
  const ProcessResult result = RunProcess(executable, {"-d"}, full_script, options.timeout_s);
  if (result.exit_status != 0) throw GnuplotError("gnuplot: " + OneLineError(result.stderr_text));
  std::string bytes = ReadWholeFile(output);
  if (bytes.empty()) throw GnuplotError("gnuplot: the script drew nothing");
  return bytes;
}

// ---------------------------------------------------------------- SVG text

// Applies `rewrite` to the inside of every tag (<...>), never to text content,
// so that a title that reads like an attribute is left alone.
template <typename Rewrite>
std::string RewriteTags(const std::string& svg, Rewrite rewrite) {
  std::string out;
  out.reserve(svg.size() + svg.size() / 8);
  size_t pos = 0;
  while (pos < svg.size()) {
    const size_t open = svg.find('<', pos);
    if (open == std::string::npos) break;
    size_t close = open + 1;
    char quote = 0;
    for (; close < svg.size(); ++close) {
      const char c = svg[close];
      if (quote != 0) {
        if (c == quote) quote = 0;
      } else if (c == '"' || c == '\'') {
        quote = c;
      } else if (c == '>') {
        break;
      }
    }
    out.append(svg, pos, open - pos);
    out += rewrite(svg.substr(open, close + 1 - open));
    pos = close + 1;
  }
  if (pos < svg.size()) out.append(svg, pos, std::string::npos);
  return out;
}

// Removes the first element `<tag ...>...</tag>` (and the line end after it)
// whose start lies before `limit`.
void EraseElementBefore(std::string& svg, const std::string& tag, size_t limit) {
  const size_t start = svg.find("<" + tag);
  if (start == std::string::npos || start >= limit) return;
  const std::string end_tag = "</" + tag + ">";
  size_t end = svg.find(end_tag, start);
  if (end == std::string::npos) return;
  end += end_tag.size();
  if (end < svg.size() && svg[end] == '\n') ++end;
  svg.erase(start, end - start);
}

void EraseDeclaration(std::string& svg, const std::string& opening) {
  const size_t start = svg.find(opening);
  if (start == std::string::npos) return;
  size_t end = svg.find('>', start);
  if (end == std::string::npos) return;
  ++end;
  while (end < svg.size() && (svg[end] == '\n' || svg[end] == '\r')) ++end;
  svg.erase(start, end - start);
}

}  // namespace

bool GnuplotAvailable(const GnuplotOptions& options) {
  try {
    return RunProcess(ResolveExecutable(options), {"--version"}, "", options.timeout_s).exit_status == 0;
  } catch (const GnuplotError&) {
    return false;
  }
}

std::string RenderSvg(const std::string& script, const std::string& id_prefix, const GnuplotOptions& options) {
  const std::string terminal = "set terminal svg size " + std::to_string(options.width_px) + "," +
                               std::to_string(options.height_px) +
                               " dynamic enhanced font 'Sans,11' background '#ffffff'";
  const std::string svg = StripSvgVolatile(RenderWith(terminal, "plot.svg", script, options));
  return id_prefix.empty() ? svg : PrefixSvgIds(svg, id_prefix);
}

std::string RenderPng(const std::string& script, const GnuplotOptions& options) {
  const std::string terminal = "set terminal pngcairo size " + std::to_string(options.width_px) + "," +
                               std::to_string(options.height_px) +
                               " enhanced font 'Sans,11' background '#ffffff'";
  return RenderWith(terminal, "plot.png", script, options);
}

std::string PrefixSvgIds(const std::string& svg, const std::string& prefix) {
  // id="X" / id='X'; url(#X) / url('#X'); href="#X" (also xlink:href). Never
  // href="data:..." (gnuplot's images).
  static const std::regex kId(R"((\sid\s*=\s*)(["']))");
  static const std::regex kUrl(R"((url\(\s*["']?)#)");
  static const std::regex kHref(R"((href\s*=\s*["'])#)");
  const std::string id_replacement = "$1$2" + prefix + "-";
  const std::string ref_replacement = "$1#" + prefix + "-";
  return RewriteTags(svg, [&](const std::string& tag) {
    std::string out = std::regex_replace(tag, kId, id_replacement);
    out = std::regex_replace(out, kUrl, ref_replacement);
    return std::regex_replace(out, kHref, ref_replacement);
  });
}

std::string StripSvgVolatile(const std::string& svg) {
  std::string out = svg;
  EraseDeclaration(out, "<?xml");
  EraseDeclaration(out, "<!DOCTYPE");
  // The document's own <title> and <desc> stand before the first group; the
  // <title> of each plotted series (a tooltip) inside the groups stays.
  const size_t first_group = out.find("<g");
  EraseElementBefore(out, "desc", first_group);
  EraseElementBefore(out, "title", out.find("<g"));
  return out;
}

std::string Datablock(const std::string& name, const std::vector<std::vector<double>>& rows) {
  std::string out = "$" + name + " << EOD\n";
  for (const std::vector<double>& row : rows) {
    for (size_t i = 0; i < row.size(); ++i) {
      if (i > 0) out += ' ';
      out += GnuplotNumber(row[i]);
    }
    out += '\n';
  }
  out += "EOD\n";
  return out;
}

std::string GnuplotNumber(double value) {
  if (!std::isfinite(value)) return "NaN";
  char text[32];
  const auto result = std::to_chars(text, text + sizeof(text), value, std::chars_format::general, 9);
  return std::string(text, result.ptr);
}

std::string GnuplotQuote(const std::string& text) {
  // Inside single quotes gnuplot expands nothing (no backslash escapes, no
  // `command` or @macro substitution); a line end would end the command, so
  // it becomes a space.
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') {
      out += "''";
    } else if (c == '\n' || c == '\r') {
      out += ' ';
    } else {
      out += c;
    }
  }
  out += "'";
  return out;
}

}  // namespace rovio
