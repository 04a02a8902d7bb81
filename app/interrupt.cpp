#include "app/interrupt.hpp"

#include <csignal>
#include <initializer_list>

namespace gyrocal {

namespace {
volatile std::sig_atomic_t g_signal = 0;
extern "C" void on_signal(int signal) {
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
