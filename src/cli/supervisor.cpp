#include "cli/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/interrupt.hpp"

namespace strata {
namespace {

using json = nlohmann::json;
using Clock = std::chrono::steady_clock;

// The commands and replies are one JSON object a line each way.
bool write_all(int fd, const std::string& s) {
  std::size_t done = 0;
  while (done < s.size()) {
    const ssize_t n = ::write(fd, s.data() + done, s.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

// The next line from a blocking fd; false at its end.
bool read_line(int fd, std::string& buf, std::string& line) {
  for (;;) {
    const auto nl = buf.find('\n');
    if (nl != std::string::npos) {
      line = buf.substr(0, nl);
      buf.erase(0, nl + 1);
      return true;
    }
    char chunk[4096];
    const ssize_t n = ::read(fd, chunk, sizeof chunk);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    buf.append(chunk, static_cast<std::size_t>(n));
  }
}

// Every field of a report, so that an isolated run reports what an
// in-process one does.
json report_json(const JobReport& r) {
  auto num = [](double v) { return std::isfinite(v) ? json(v) : json(nullptr); };
  auto nums = [&](const std::vector<double>& v) {
    json a = json::array();
    for (double x : v) a.push_back(num(x));
    return a;
  };
  return {{"name", r.name},
          {"status", r.status},
          {"estimate", num(r.estimate)},
          {"stderr", num(r.standard_error)},
          {"samples", r.samples},
          {"seconds", r.seconds},
          {"why", r.why},
          {"chi2_dof", r.chi2_dof ? num(*r.chi2_dof) : json(nullptr)},
          {"reliable", r.reliable ? json(*r.reliable) : json(nullptr)},
          {"estimates", nums(r.estimates)},
          {"errors", nums(r.errors)}};
}

JobReport report_of(const json& j) {
  auto num = [](const json& v) { return v.is_number() ? v.get<double>() : NAN; };
  JobReport r{j.at("name").get<std::string>(), j.at("status").get<std::string>(),
              num(j.at("estimate")),           num(j.at("stderr")),
              j.at("samples").get<std::uint64_t>(), j.at("seconds").get<double>()};
  r.why = j.at("why").get<std::string>();
  if (!j.at("chi2_dof").is_null()) r.chi2_dof = num(j.at("chi2_dof"));
  if (!j.at("reliable").is_null()) r.reliable = j.at("reliable").get<bool>();
  for (const auto& v : j.at("estimates")) r.estimates.push_back(num(v));
  for (const auto& v : j.at("errors")) r.errors.push_back(num(v));
  return r;
}

// A test hook, read by the worker only: STRATA_FAULT_BUILD=<job name>:crash
// or :hang makes the build of that job die of SIGSEGV, or never end, as a
// compiler fault would. No valid integrand is known to do either reliably.
void injected_build_fault(const Job& job) {
  const char* spec = std::getenv("STRATA_FAULT_BUILD");
  if (!spec) return;
  const std::string s = spec;
  const auto colon = s.rfind(':');
  if (colon == std::string::npos || s.substr(0, colon) != job.name) return;
  const std::string what = s.substr(colon + 1);
  if (what == "crash") {
    std::signal(SIGSEGV, SIG_DFL);
    std::raise(SIGSEGV);
  } else if (what == "hang") {
    for (;;) ::pause();
  }
}

// The worker: an in-process executor driven by the supervisor's commands.
// It writes its lines to std::cout and std::cerr (pipes to the supervisor)
// and flushes them before each reply, so they arrive before the reply does.
[[noreturn]] void worker_main(int cmd_fd, int msg_fd, const std::vector<Job>& jobs, Work& work,
                              const RunRequest& req) {
  std::cout << std::unitbuf;
  int code = 0;
  try {
    auto ex = in_process_executor(jobs, work, req, std::cout, std::cerr, [msg_fd](double s) {
      write_all(msg_fd, json{{"launched", s}}.dump() + "\n");
    });
    std::string buf, line;
    while (read_line(cmd_fd, buf, line)) {
      const json c = json::parse(line);
      const std::string op = c.at("op");
      json reply;
      if (op == "open") {
        reply["ok"] = ex->open(c.at("announce").get<bool>());
      } else if (op == "build") {
        const std::size_t i = c.at("i").get<std::size_t>();
        injected_build_fault(jobs[i]);
        const BuildOutcome b = ex->build(i);
        reply = {{"built", b.status == BuildOutcome::Status::Built},
                 {"refusal", b.refusal},
                 {"describe", b.describe}};
      } else if (op == "run") {
        reply["report"] = report_json(ex->run(c.at("i").get<std::size_t>()));
      } else {
        break;
      }
      std::cout.flush();
      std::cerr.flush();
      if (!write_all(msg_fd, reply.dump() + "\n")) break;
    }
  } catch (const std::exception& e) {
    std::cerr << "error: the worker process failed: " << e.what() << std::endl;
    code = 3;
  }
  std::cout.flush();
  std::cerr.flush();
  // No static destructors: what the worker holds goes with the process.
  ::_exit(code);
}

std::string hint_for(int sig) {
  switch (sig) {
    case SIGSEGV:
    case SIGBUS:
      return " (does the integrand read or write outside x[0..dims-1] or an array of its own?)";
    case SIGILL:
      return " (inline assembly in the integrand, or a fault of the OpenCL compiler?)";
    case SIGFPE:
      return " (an integer division by zero in the integrand?)";
    case SIGABRT:
      return " (the OpenCL runtime aborted: its message, if it left one, is above)";
    case SIGKILL:
      return " (killed from outside: out of memory?)";
    default:
      return "";
  }
}

// What ended a worker, for messages: a signal's name or an exit status.
std::string death_of(int status) {
  if (WIFSIGNALED(status)) return signal_name(WTERMSIG(status));
  return "exit status " + std::to_string(WEXITSTATUS(status));
}

class Isolated : public Executor {
 public:
  Isolated(const std::vector<Job>& jobs, Work& work, const RunRequest& req, std::ostream& out,
           std::ostream& err)
      : jobs_(jobs), work_(work), req_(req), out_(out), err_(err) {
    // A write to a worker that has just died fails with EPIPE instead of
    // ending the supervisor.
    old_pipe_ = std::signal(SIGPIPE, SIG_IGN);
  }
  ~Isolated() override {
    stop_worker();
    std::signal(SIGPIPE, old_pipe_);
  }

  bool open(bool announce) override {
    if (!spawn()) return false;
    send({{"op", "open"}, {"announce", announce}});
    const auto r = await(std::nullopt, false);
    if (r) return r->at("ok").get<bool>();
    if (!aborted_)
      err_ << "error: the worker process died while opening the OpenCL device ("
           << death_of(status_) << ")" << std::endl;
    return false;
  }

  BuildOutcome build(std::size_t i) override {
    BuildOutcome b;
    if (aborted_ || !ensure()) return b;
    const Job& j = jobs_[i];
    const std::optional<double> limit = time_limit_of(j, req_);
    send({{"op", "build"}, {"i", i}});
    const auto r = await(deadline_after(limit), false);
    if (r) {
      if (r->at("built").get<bool>()) b.status = BuildOutcome::Status::Built;
      b.refusal = r->at("refusal").get<std::string>();
      b.describe = r->at("describe").get<std::string>();
      return b;
    }
    if (aborted_) return b;
    if (killed_ == Kill::Limit) {
      char lim[32], grace[32];
      std::snprintf(lim, sizeof lim, "%g", *limit);
      std::snprintf(grace, sizeof grace, "%g", kStopGraceSeconds);
      b.status = BuildOutcome::Status::TimedOut;
      err_ << "error: " << j.file << ":" << j.line << ": job '" << j.name
           << "': building its kernels ran past its time limit of " << lim << " s and " << grace
           << " s more (an OpenCL compiler that never ends?), so its worker was killed; the "
              "job cannot run"
           << std::endl;
      return b;
    }
    b.status = BuildOutcome::Status::Crashed;
    b.signal = WIFSIGNALED(status_) ? WTERMSIG(status_) : 0;
    err_ << "error: " << j.file << ":" << j.line << ": job '" << j.name
         << "': building its kernels crashed the OpenCL compiler (" << death_of(status_)
         << "); the job cannot run" << std::endl;
    return b;
  }

  JobReport run(std::size_t i) override {
    const Job& job = jobs_[i];
    JobReport rep{job.name, "failed", NAN, NAN, job.samples, 0};
    if (aborted_) {
      rep.status = "not run";
      return rep;
    }
    if (!ensure()) return rep;
    const auto t0 = Clock::now();
    const std::optional<double> limit = time_limit_of(job, req_);
    send({{"op", "run"}, {"i", i}});
    const auto r = await(deadline_after(limit, t0), true);
    if (r) return report_of(r->at("report"));

    rep.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::string kept = work_.kept_after_kill(i);
    char grace[32];
    std::snprintf(grace, sizeof grace, "%g", kStopGraceSeconds);
    switch (killed_) {
      case Kill::Limit: {
        char lim[32];
        std::snprintf(lim, sizeof lim, "%g", *limit);
        rep.status = "timed out";
        err_ << "error: job '" << job.name << "' ran past its time limit of " << lim
             << " s and did not stop within " << grace
             << " s more, nor within twice its longest launch (a launch that never ends?), so "
                "its worker was killed"
             << kept
             << std::endl;
        break;
      }
      case Kill::Signal:
        rep.status = "interrupted";
        err_ << job.name << ": did not stop within " << grace
             << " s of the signal, nor within twice its longest launch (a launch that never "
                "ends?), so its worker was killed"
             << kept
             << std::endl;
        break;
      case Kill::Second:
        rep.status = "interrupted";
        err_ << job.name << ": stopped at once by a second signal" << kept << std::endl;
        break;
      case Kill::None:
        if (WIFSIGNALED(status_)) {
          rep.status = "crashed (" + short_signal_name(WTERMSIG(status_)) + ")";
          err_ << "error: job '" << job.name << "' crashed: its worker process died of "
               << signal_name(WTERMSIG(status_)) << hint_for(WTERMSIG(status_)) << kept
               << "; the other jobs go on" << std::endl;
        } else {
          rep.status = "crashed";
          err_ << "error: job '" << job.name << "' crashed: its worker process ended with "
               << death_of(status_) << kept << "; the other jobs go on" << std::endl;
        }
        break;
    }
    return rep;
  }

  bool aborted() const override { return aborted_; }

 private:
  enum class Kill { None, Limit, Signal, Second };
  struct Worker {
    pid_t pid = -1;
    int cmd = -1, msg = -1, out = -1, err = -1;
    std::string inbox;
  };

  bool spawn() {
    int cmd[2], msg[2], o[2], e[2];
    if (::pipe2(cmd, O_CLOEXEC) || ::pipe2(msg, O_CLOEXEC) || ::pipe2(o, O_CLOEXEC) ||
        ::pipe2(e, O_CLOEXEC)) {
      err_ << "error: cannot make pipes for a worker process: " << std::strerror(errno)
           << std::endl;
      return false;
    }
    // Nothing buffered here may be written twice, once by each process.
    out_.flush();
    err_.flush();
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    const pid_t parent = ::getpid();
    const pid_t pid = ::fork();
    if (pid < 0) {
      err_ << "error: cannot start a worker process: " << std::strerror(errno) << std::endl;
      for (int fd : {cmd[0], cmd[1], msg[0], msg[1], o[0], o[1], e[0], e[1]}) ::close(fd);
      return false;
    }
    if (pid == 0) {
      // The worker ends with its supervisor, however that ends (SIGKILL too).
      ::prctl(PR_SET_PDEATHSIG, SIGKILL);
      if (::getppid() != parent) ::_exit(1);
      ::dup2(o[1], STDOUT_FILENO);
      ::dup2(e[1], STDERR_FILENO);
      // Nothing else of the supervisor's stays open here: not the locks it
      // holds (they must end with it), not an earlier worker's pipes.
      const unsigned lo = static_cast<unsigned>(std::min(cmd[0], msg[1]));
      const unsigned hi = static_cast<unsigned>(std::max(cmd[0], msg[1]));
      ::close_range(3, lo - 1, 0);
      ::close_range(lo + 1, hi - 1, 0);
      ::close_range(hi + 1, ~0u, 0);
      worker_main(cmd[0], msg[1], jobs_, work_, req_);
    }
    for (int fd : {cmd[0], msg[1], o[1], e[1]}) ::close(fd);
    for (int fd : {msg[0], o[0], e[0]}) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) | O_NONBLOCK);
    w_ = Worker{pid, cmd[1], msg[0], o[0], e[0], {}};
    return true;
  }

  static std::optional<Clock::time_point> deadline_after(std::optional<double> seconds,
                                                        Clock::time_point from = Clock::now()) {
    if (!seconds) return std::nullopt;
    return from + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>(*seconds));
  }

  // A live worker with the device open: the one there is, or a fresh one
  // (which does not name the device again).
  bool ensure() {
    if (w_) return true;
    if (!open(false)) {
      err_ << "error: a fresh worker process could not open the device" << std::endl;
      return false;
    }
    return true;
  }

  void send(const json& c) {
    // A worker that died already is found by await().
    if (w_) write_all(w_->cmd, c.dump() + "\n");
  }

  // Passes on whatever the worker has written; false at the end of `fd`.
  bool forward(int fd, std::ostream& to) {
    char buf[8192];
    for (;;) {
      const ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) {
        to.write(buf, n);
        to.flush();
        continue;
      }
      if (n < 0 && errno == EINTR) continue;
      return n < 0;  // EAGAIN: open but empty
    }
  }

  void close_worker() {
    for (int fd : {w_->cmd, w_->msg, w_->out, w_->err})
      if (fd >= 0) ::close(fd);
    w_.reset();
  }

  // The worker's next reply, passing on its output and signals meanwhile;
  // nullopt when it died (status_ and killed_ say how). `limit_at`: when the
  // job's time is up, its worker then killed after the grace (a build, which
  // cannot be asked to stop, has the grace too: a build just past the limit
  // is more likely slow than endless).
  std::optional<json> await(std::optional<Clock::time_point> limit_at, bool pass_signals) {
    killed_ = Kill::None;
    // Asked to stop (a signal passed on, the time limit reached), a worker
    // has the grace, or twice its job's longest launch if that is longer,
    // from then or from its last launch's end, whichever is later: a launch
    // that ended is no endless one, and the next may take as long.
    std::optional<Clock::time_point> asked;
    Kill asked_for = Kill::None;
    auto last_launch = Clock::now();
    double longest = 0;
    bool out_open = true, err_open = true, passed = false;
    for (;;) {
      const auto now = Clock::now();
      const int n = interrupt_count();
      if (n >= 2 && !aborted_) {
        ::kill(w_->pid, SIGKILL);
        killed_ = Kill::Second;
        aborted_ = true;
      }
      // A build is left to finish: nothing runs after it anyway.
      if (n >= 1 && pass_signals && !passed && killed_ == Kill::None) {
        ::kill(w_->pid, interrupt_signal());
        passed = true;
        if (!asked) {
          asked = now;
          asked_for = Kill::Signal;
        }
      }
      if (limit_at && now >= *limit_at && !asked) {
        asked = *limit_at;
        asked_for = Kill::Limit;
      }
      if (asked && killed_ == Kill::None) {
        const double allowed = std::max(kStopGraceSeconds, 2 * longest);
        const auto deadline = std::max(*asked, last_launch) +
                              std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(allowed));
        if (now >= deadline) {
          ::kill(w_->pid, SIGKILL);
          killed_ = asked_for;
        }
      }
      pollfd fds[3] = {{w_->msg, POLLIN, 0},
                       {out_open ? w_->out : -1, POLLIN, 0},
                       {err_open ? w_->err : -1, POLLIN, 0}};
      const int ready = ::poll(fds, 3, 20);
      if (ready < 0 && errno != EINTR) break;
      if (ready <= 0) continue;
      if (fds[1].revents) out_open = forward(w_->out, out_);
      if (fds[2].revents) err_open = forward(w_->err, err_);
      if (fds[0].revents) {
        char buf[4096];
        const ssize_t got = ::read(w_->msg, buf, sizeof buf);
        if (got < 0 && (errno == EINTR || errno == EAGAIN)) continue;
        if (got <= 0) break;  // the worker is gone
        w_->inbox.append(buf, static_cast<std::size_t>(got));
        for (auto nl = w_->inbox.find('\n'); nl != std::string::npos;
             nl = w_->inbox.find('\n')) {
          const json m = json::parse(w_->inbox.substr(0, nl));
          w_->inbox.erase(0, nl + 1);
          if (m.contains("launched")) {
            last_launch = Clock::now();
            longest = std::max(longest, m["launched"].get<double>());
            continue;
          }
          // What the worker printed before its reply is in the pipes already.
          forward(w_->out, out_);
          forward(w_->err, err_);
          return m;
        }
      }
    }
    int st = 0;
    while (::waitpid(w_->pid, &st, 0) < 0 && errno == EINTR) {
    }
    status_ = st;
    forward(w_->out, out_);
    forward(w_->err, err_);
    close_worker();
    return std::nullopt;
  }

  // An idle worker ends when its commands end; one that does not, in a
  // second, is killed.
  void stop_worker() {
    if (!w_) return;
    ::close(w_->cmd);
    w_->cmd = -1;
    int st = 0;
    for (int i = 0; i < 100; ++i) {
      if (::waitpid(w_->pid, &st, WNOHANG) == w_->pid) {
        forward(w_->out, out_);
        forward(w_->err, err_);
        close_worker();
        return;
      }
      forward(w_->out, out_);
      forward(w_->err, err_);
      ::usleep(10000);
    }
    ::kill(w_->pid, SIGKILL);
    ::waitpid(w_->pid, &st, 0);
    close_worker();
  }

  const std::vector<Job>& jobs_;
  Work& work_;
  const RunRequest& req_;
  std::ostream &out_, &err_;
  std::optional<Worker> w_;
  int status_ = 0;
  Kill killed_ = Kill::None;
  bool aborted_ = false;
  void (*old_pipe_)(int) = SIG_DFL;
};

}  // namespace

std::string short_signal_name(int sig) {
  switch (sig) {
    case SIGSEGV: return "SIGSEGV";
    case SIGBUS: return "SIGBUS";
    case SIGILL: return "SIGILL";
    case SIGFPE: return "SIGFPE";
    case SIGABRT: return "SIGABRT";
    case SIGKILL: return "SIGKILL";
    case SIGTERM: return "SIGTERM";
    case SIGINT: return "SIGINT";
    case SIGTRAP: return "SIGTRAP";
    case SIGSYS: return "SIGSYS";
    default: return "signal " + std::to_string(sig);
  }
}

std::string signal_name(int sig) {
  const char* what = ::strsignal(sig);
  std::string s = short_signal_name(sig);
  if (what) {
    std::string w = what;
    if (!w.empty()) w[0] = static_cast<char>(std::tolower(static_cast<unsigned char>(w[0])));
    s += " (" + w + ")";
  }
  return s;
}

std::unique_ptr<Executor> isolated_executor(const std::vector<Job>& jobs, Work& work,
                                            const RunRequest& req, std::ostream& out,
                                            std::ostream& err) {
  return std::make_unique<Isolated>(jobs, work, req, out, err);
}

}  // namespace strata
