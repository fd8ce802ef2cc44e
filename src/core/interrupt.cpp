#include "core/interrupt.hpp"

#include <atomic>
#include <csignal>

namespace strata {
namespace {

// Lock-free, so the handler may set it from whichever thread the signal
// lands on (PoCL's workers included) and the run loop read it from its own.
std::atomic<int> g_signal{0};
static_assert(std::atomic<int>::is_always_lock_free);
struct sigaction g_old_int, g_old_term;

extern "C" void on_signal(int sig) { g_signal.store(sig, std::memory_order_relaxed); }

}  // namespace

InterruptGuard::InterruptGuard() {
  g_signal = 0;
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  // SA_RESETHAND: the next signal ends the process the default way.
  // SA_RESTART: a system call the signal interrupts (the checkpoint's write)
  // goes on instead of failing.
  sa.sa_flags = SA_RESETHAND | SA_RESTART;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptGuard::~InterruptGuard() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

int interrupt_signal() { return g_signal.load(std::memory_order_relaxed); }
int interrupt_exit_status() {
  const int s = interrupt_signal();
  return s ? 128 + s : 0;
}

}  // namespace strata
