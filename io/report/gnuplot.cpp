#include "io/report/gnuplot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace gyrocal {

namespace {

// A temporary file that is removed when the object goes.
class TempFile {
 public:
  TempFile() {
    std::string pattern = (std::filesystem::temp_directory_path() / "gyrocal-plot-XXXXXX").string();
    const int fd = ::mkstemp(pattern.data());
    if (fd >= 0) {
      ::close(fd);
      path_ = pattern;
    }
  }
  ~TempFile() {
    if (!path_.empty()) std::remove(path_.c_str());
  }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

}  // namespace

std::string gnuplot_quoted(const std::string& text) {
  std::string out = "\"";
  for (char c : text) {
    if (c == '\\' || c == '"') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

Result<std::string> gnuplot_svg(const std::string& script) {
  TempFile script_file, errors;
  if (script_file.path().empty() || errors.path().empty())
    return io_error("cannot create a temporary file for gnuplot");
  {
    std::ofstream out(script_file.path(), std::ios::binary);
    out << script;
    out.flush();
    if (!out)
      return io_error("cannot write the gnuplot script to " + script_file.path() + ": " +
                      std::strerror(errno));
  }
  const std::string command = "gnuplot " + script_file.path() + " 2>" + errors.path();
  FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) return io_error("cannot run gnuplot");
  std::string svg;
  std::array<char, 65536> buffer;
  size_t n;
  while ((n = std::fread(buffer.data(), 1, buffer.size(), pipe)) > 0) svg.append(buffer.data(), n);
  const int status = ::pclose(pipe);
  std::stringstream message;
  message << std::ifstream(errors.path()).rdbuf();
  if (status == -1)
    return io_error(std::string("cannot wait for gnuplot: ") + std::strerror(errno));
  // Killed by a signal: seen directly, or as the shell's 128 + signal.
  const int signal = WIFSIGNALED(status)                              ? WTERMSIG(status)
                     : WIFEXITED(status) && WEXITSTATUS(status) > 128 ? WEXITSTATUS(status) - 128
                                                                      : 0;
  if (signal)
    return io_error(std::string("gnuplot was killed by a signal (") + strsignal(signal) + ")" +
                    (message.str().empty() ? "" : ": " + message.str()));
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    return io_error("gnuplot is not installed: scripts/setup installs it (Debian's gnuplot-nox)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0 || svg.find("<svg") == std::string::npos)
    return io_error("gnuplot failed: " + message.str());
  return svg.substr(svg.find("<svg"));  // without the XML prolog, to sit inside HTML
}

}  // namespace gyrocal
