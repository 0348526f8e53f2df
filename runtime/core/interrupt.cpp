#include "core/interrupt.h"

#include <atomic>
#include <csignal>

namespace stfx {

namespace {

std::atomic<int> g_signal{0};

extern "C" void on_interrupt(int signal) {
  g_signal.store(signal);
  std::signal(signal, SIG_DFL);  // a second one ends the process
}

}  // namespace

void install_interrupt_handlers() {
  std::signal(SIGINT, on_interrupt);
  std::signal(SIGTERM, on_interrupt);
}

bool interrupted() {
  return g_signal.load(std::memory_order_relaxed) != 0;
}

int interrupt_signal() {
  const int signal = g_signal.load();
  return signal == 0 ? SIGINT : signal;
}

const char* interrupt_name() {
  return interrupt_signal() == SIGTERM ? "interrupted by SIGTERM" : "interrupted by SIGINT";
}

void simulate_interrupt(int signal) {
  g_signal.store(signal);
}

}  // namespace stfx
