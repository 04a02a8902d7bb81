#include "io/serial/serial_port.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <libserialport.h>
#include <poll.h>
#include <termios.h>
#include <unistd.h>

#include <cerrno>
#include <climits>
#include <cstdlib>
#include <cstring>
#include <filesystem>

namespace gyrocal {

namespace {

std::string last_error() {
  char* message = sp_last_error_message();
  std::string out = message ? message : "no reason given";
  sp_free_error_message(message);
  return out;
}

Error unplugged(const std::string& where, const std::string& path, const std::string& why) {
  return Error{ErrorCode::kDevice,
               fmt::format("{}: reading {} failed: {} (unplugged?); the steps already captured are "
                           "saved",
                           where, path, why)};
}

class LibserialportPort final : public SerialPort {
 public:
  LibserialportPort(sp_port* port, std::string path, std::string where)
      : port_(port), path_(std::move(path)), where_(std::move(where)) {}
  ~LibserialportPort() override {
    sp_close(port_);
    sp_free_port(port_);
  }
  Result<size_t> read(std::span<char> buffer, int timeout_ms) override {
    const int got = timeout_ms > 0 ? sp_blocking_read_next(port_, buffer.data(), buffer.size(),
                                                           static_cast<unsigned>(timeout_ms))
                                   : sp_nonblocking_read(port_, buffer.data(), buffer.size());
    if (got < 0) return unplugged(where_, path_, last_error());
    // A USB adapter pulled out can read as silence rather than an error: its node is gone.
    if (got == 0 && !std::filesystem::exists(path_))
      return unplugged(where_, path_, path_ + " is gone");
    return static_cast<size_t>(got);
  }
  void flush_input() override { sp_flush(port_, SP_BUF_INPUT); }

 private:
  sp_port* port_;
  std::string path_, where_;
};

class PtyPort final : public SerialPort {
 public:
  PtyPort(int fd, std::string path, std::string where)
      : fd_(fd), path_(std::move(path)), where_(std::move(where)) {}
  ~PtyPort() override { ::close(fd_); }
  Result<size_t> read(std::span<char> buffer, int timeout_ms) override {
    pollfd p{fd_, POLLIN, 0};
    const int ready = ::poll(&p, 1, std::max(0, timeout_ms));
    if (ready < 0 && errno != EINTR) return unplugged(where_, path_, std::strerror(errno));
    if (ready <= 0) return size_t{0};
    const ssize_t got = ::read(fd_, buffer.data(), buffer.size());
    if (got > 0) return static_cast<size_t>(got);
    if (got < 0 && (errno == EAGAIN || errno == EINTR)) return size_t{0};
    return unplugged(where_, path_, got == 0 ? "the other end closed" : std::strerror(errno));
  }
  void flush_input() override { tcflush(fd_, TCIFLUSH); }

 private:
  int fd_;
  std::string path_, where_;
};

speed_t termios_speed(int baud) {
  switch (baud) {
    case 9600:
      return B9600;
    case 19200:
      return B19200;
    case 38400:
      return B38400;
    case 57600:
      return B57600;
    case 115200:
      return B115200;
    case 230400:
      return B230400;
    case 460800:
      return B460800;
    case 921600:
      return B921600;
    default:
      return B115200;  // a pty has no line: its speed is only recorded
  }
}

bool is_pseudo_terminal(const std::string& path) {
  char resolved[PATH_MAX];
  return ::realpath(path.c_str(), resolved) && std::strncmp(resolved, "/dev/pts/", 9) == 0;
}

Result<std::unique_ptr<SerialPort>> open_pty(const std::string& path, int baud,
                                             const std::string& where) {
  const int fd = ::open(path.c_str(), O_RDWR | O_NOCTTY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0)
    return Error{ErrorCode::kDevice,
                 fmt::format("{}: cannot open {}: {}", where, path, std::strerror(errno))};
  termios t{};
  if (tcgetattr(fd, &t) == 0) {
    cfmakeraw(&t);
    cfsetspeed(&t, termios_speed(baud));
    tcsetattr(fd, TCSANOW, &t);
  }
  return std::unique_ptr<SerialPort>(std::make_unique<PtyPort>(fd, path, where));
}

}  // namespace

std::string serial_permission_advice() {
  return "add yourself to the port's group (sudo usermod -aG dialout $USER, then log in again), "
         "or install gyrocal's udev rule: sudo cp data/udev/70-gyrocal.rules /etc/udev/rules.d/ "
         "&& sudo udevadm control --reload-rules (docs/devices.md)";
}

Result<std::unique_ptr<SerialPort>> open_serial_port(const std::string& path, int baud,
                                                     const std::string& where) {
  if (!std::filesystem::exists(path))
    return Error{ErrorCode::kDevice, fmt::format("{}: no serial port {} (unplugged?); `gyrocal "
                                                 "devices` lists the ports this machine has",
                                                 where, path)};
  if (::access(path.c_str(), R_OK | W_OK) != 0 && (errno == EACCES || errno == EPERM))
    return Error{ErrorCode::kDevice, fmt::format("{}: permission denied on {}; {}", where, path,
                                                 serial_permission_advice())};
  if (is_pseudo_terminal(path)) return open_pty(path, baud, where);
  sp_port* port = nullptr;
  if (sp_get_port_by_name(path.c_str(), &port) != SP_OK)
    return Error{ErrorCode::kDevice, fmt::format("{}: {} is not a serial port libserialport knows: "
                                                 "{}",
                                                 where, path, last_error())};
  if (sp_open(port, SP_MODE_READ_WRITE) != SP_OK) {
    const std::string why = last_error();
    sp_free_port(port);
    return Error{ErrorCode::kDevice, fmt::format("{}: cannot open {}: {}", where, path, why)};
  }
  if (sp_set_baudrate(port, baud) != SP_OK || sp_set_bits(port, 8) != SP_OK ||
      sp_set_parity(port, SP_PARITY_NONE) != SP_OK || sp_set_stopbits(port, 1) != SP_OK ||
      sp_set_flowcontrol(port, SP_FLOWCONTROL_NONE) != SP_OK) {
    const std::string why = last_error();
    sp_close(port);
    sp_free_port(port);
    return Error{ErrorCode::kDevice,
                 fmt::format("{}: cannot set {} to {} baud 8N1: {}", where, path, baud, why)};
  }
  return std::unique_ptr<SerialPort>(std::make_unique<LibserialportPort>(port, path, where));
}

Result<std::vector<SerialPortInfo>> list_serial_ports() {
  sp_port** ports = nullptr;
  if (sp_list_ports(&ports) != SP_OK)
    return Error{ErrorCode::kDevice, "listing the serial ports failed: " + last_error()};
  std::vector<SerialPortInfo> out;
  auto text = [](const char* s) { return s ? std::string(s) : std::string(); };
  for (sp_port** p = ports; *p; ++p) {
    SerialPortInfo info;
    info.path = text(sp_get_port_name(*p));
    info.description = text(sp_get_port_description(*p));
    if (sp_get_port_transport(*p) == SP_TRANSPORT_USB) {
      sp_get_port_usb_vid_pid(*p, &info.usb_vid, &info.usb_pid);
      info.manufacturer = text(sp_get_port_usb_manufacturer(*p));
      info.product = text(sp_get_port_usb_product(*p));
      info.serial = text(sp_get_port_usb_serial(*p));
    }
    info.accessible = ::access(info.path.c_str(), R_OK | W_OK) == 0;
    out.push_back(std::move(info));
  }
  sp_free_port_list(ports);
  return out;
}

}  // namespace gyrocal
