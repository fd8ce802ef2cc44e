#include "core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace strata {
namespace {

// Lock-free, so the handler may set them from whichever thread the signal
// lands on (PoCL's workers included) and the run loop read them from its own.
std::atomic<int> g_signal{0};
std::atomic<int> g_count{0};
static_assert(std::atomic<int>::is_always_lock_free);
struct sigaction g_old_int, g_old_term;

extern "C" void on_signal(int sig) {
  int none = 0;
  g_signal.compare_exchange_strong(none, sig, std::memory_order_relaxed);
  g_count.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace

InterruptGuard::InterruptGuard(Mode mode) {
  g_signal = 0;
  g_count = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  // SA_RESETHAND: the next signal ends the process the default way.
  // SA_RESTART: a system call the signal interrupts (the checkpoint's write)
  // goes on instead of failing.
  sa.sa_flags = SA_RESTART | (mode == Mode::SecondSignalKills ? SA_RESETHAND : 0);
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
int interrupt_count() { return g_count.load(std::memory_order_relaxed); }
int interrupt_exit_status() {
  const int s = interrupt_signal();
  return s ? 128 + s : 0;
}

}  // namespace strata
