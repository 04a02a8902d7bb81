// A serial port opened for reading lines, and the ports this machine has. Real ports go through
// libserialport; pseudo-terminals (a socat bridge, a test's pty) through termios, because
// libserialport looks every port up in sysfs and /dev/pts/N is not there.
#pragma once

#include <memory>
#include <span>
#include <string>
#include <vector>

#include "core/base/result.hpp"

namespace gyrocal {

class SerialPort {
 public:
  virtual ~SerialPort() = default;
  // What has arrived, waiting up to `timeout_ms` for the first byte; 0 bytes on a timeout. A
  // port that has gone (unplugged) is an error that says so.
  virtual Result<size_t> read(std::span<char> buffer, int timeout_ms) = 0;
  // Drops what arrived and was not read yet.
  virtual void flush_input() = 0;
};

// Opens `path` at `baud`, 8N1, no flow control; `where` names the source in errors, which say
// what to do about a denied or missing port.
Result<std::unique_ptr<SerialPort>> open_serial_port(const std::string& path, int baud,
                                                     const std::string& where);

struct SerialPortInfo {
  std::string path, description;
  int usb_vid = -1, usb_pid = -1;  // −1 when not a USB adapter
  std::string manufacturer, product, serial;
  bool accessible = true;  // this user may open it
};
Result<std::vector<SerialPortInfo>> list_serial_ports();

// The advice for a port this user may not open.
std::string serial_permission_advice();

}  // namespace gyrocal
