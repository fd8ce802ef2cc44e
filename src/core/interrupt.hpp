#pragma once
// SIGINT and SIGTERM as a polite request to stop: while an InterruptGuard is
// alive, a signal sets a flag that the run loop polls between launches (it
// then saves a checkpoint and the command exits 130 or 143).
//
// Two modes. In-process (the default), a second signal gets the default
// action, so a stuck run can still be killed from the keyboard. Counted
// (a supervising process and its worker): every signal is only counted and
// the supervisor decides, so a worker that gets the terminal's signal and
// the one its supervisor passes on is not killed by the pair, and a
// supervisor can stop its worker before it ends itself.
namespace strata {

class InterruptGuard {
 public:
  enum class Mode { SecondSignalKills, Counted };
  explicit InterruptGuard(Mode mode = Mode::SecondSignalKills);
  ~InterruptGuard();
  InterruptGuard(const InterruptGuard&) = delete;
  InterruptGuard& operator=(const InterruptGuard&) = delete;
};

// The first signal that asked to stop, or 0.
int interrupt_signal();
// How many SIGINT/SIGTERM came while the guard was alive.
int interrupt_count();
// 128 + the signal, the shell's convention for a process stopped by one.
int interrupt_exit_status();

}  // namespace strata
