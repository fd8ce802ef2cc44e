#pragma once
// SIGINT and SIGTERM as a polite request to stop: while an InterruptGuard is
// alive, the first signal sets a flag that the run loop polls between
// launches (it then saves a checkpoint and exits 130 or 143); a second one
// gets the default action, so a stuck run can still be killed from the
// keyboard.
namespace strata {

class InterruptGuard {
 public:
  InterruptGuard();
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// The signal that asked to stop, or 0.
int interrupt_signal();
// 128 + the signal, the shell's convention for a process stopped by one.
int interrupt_exit_status();

}  // namespace strata
