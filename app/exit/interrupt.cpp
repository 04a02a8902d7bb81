#include "app/exit/interrupt.hpp"

#include <csignal>
#include <initializer_list>

namespace gyrocal {

namespace {
volatile std::sig_atomic_t g_signal = 0;
// The first signal asks the command to stop through its normal path; a second one (the
// operator pressing Ctrl-C again at a command that does not stop) ends the process as the
// signal does by default.
extern "C" void on_signal(int signal) {
  if (g_signal != 0) {
    std::signal(signal, SIG_DFL);
    std::raise(signal);
    return;
  }
  g_signal = signal;
}
}  // namespace

void catch_interrupts() {
  struct sigaction action {};
  action.sa_handler = on_signal;
  sigemptyset(&action.sa_mask);
  for (int signal : {SIGINT, SIGTERM, SIGHUP}) sigaction(signal, &action, nullptr);
}

int interrupting_signal() {
  return g_signal;
}

int interrupted_exit_code() {
  const int signal = g_signal;
  return signal ? 128 + signal : 0;
}

}  // namespace gyrocal
