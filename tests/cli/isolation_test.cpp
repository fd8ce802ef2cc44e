// Jobs isolated from one another: a kernel, or a kernel build, that crashes
// or never returns takes down only its own job (the run goes on in a fresh worker process and
// keeps every line printed before), a time limit stops a job with its
// checkpoint kept, one SIGTERM stops even a stuck kernel, a run exits 0 when
// every job finished whatever signal came, two processes never run one job
// into one out dir, and a refused run creates nothing.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <thread>

#include "cli_support.hpp"
#include "core/checkpoint.hpp"
#include "strata/config.hpp"

namespace {

using namespace strata;
using strata::test::BuildFault;
using strata::test::Child;
using strata::test::Cli;
using strata::test::Proc;
using strata::test::read_json;
using strata::test::read_text;
using strata::test::run_strata;
using strata::test::SegvStaysASignal;
using strata::test::start_strata;
using strata::test::wait_at_most;
using Clock = std::chrono::steady_clock;
namespace fs = std::filesystem;

std::string job(const std::string& name, const std::string& integrand,
                const std::string& extra = "") {
  return "[[job]]\nname = \"" + name + "\"\ndims = 2\nintegrand = \"" + integrand +
         "\"\nsamples = 100_000\n" + extra + "\n";
}

// The summary row of a job: the last line that starts with its name and a
// space (a sweep's lines before it start so too).
std::string row(const std::string& out, const std::string& name) {
  const std::size_t at = out.rfind("\n" + name + " ");
  if (at == std::string::npos) return "";
  const std::size_t end = out.find('\n', at + 1);
  return out.substr(at + 1, end - at - 1);
}

// Waits for a path to appear, up to `seconds`.
bool wait_for_path(const fs::path& p, double seconds) {
  const auto until = Clock::now() + std::chrono::duration<double>(seconds);
  while (!fs::exists(p)) {
    if (Clock::now() > until) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  return true;
}

const std::string kRead = "return x[(int)(x[0] * 1e9)];";    // far outside x[0..1]
const std::string kEndless = "for (;;) {} return x[0];";     // never returns

using Isolation = Cli;

TEST_F(Isolation, AJobThatReadsOutOfBoundsCrashesAloneAndTheOthersRun) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") + job("wild", kRead) +
                                       job("third", "x[0] + x[1]"));
  // run_strata sends stdout to a file: the first job's line must be there all the same.
  Proc p = [&] {
    SegvStaysASignal segv;
    return run_strata("run " + cfg.string() + " --out " + out.string());
  }();
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(p.out.find("first: "), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("third: "), std::string::npos) << p.out;
  EXPECT_TRUE(fs::exists(out / "first.json"));
  EXPECT_TRUE(fs::exists(out / "third.json"));
  EXPECT_FALSE(fs::exists(out / "wild.json"));
  EXPECT_NE(row(p.out, "first").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "wild").find("crashed (SIGSEGV)"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "third").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("job 'wild' crashed"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("outside x[0..dims-1]"), std::string::npos) << p.err;
  // The fresh worker does not name the device again.
  std::size_t devices = 0;
  for (std::size_t at = 0; (at = p.out.find("device: ", at)) != std::string::npos; ++at) ++devices;
  EXPECT_EQ(devices, 1u) << p.out;
}

TEST_F(Isolation, ABuildCrashRunsNothingOrWithKeepGoingTheOthers) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") + job("mid", "x[0]") +
                                       job("third", "x[0] + x[1]"));
  BuildFault fault("mid:crash");
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(p.status, 2) << p.out << p.err;
  EXPECT_NE(p.err.find("job 'mid': building its kernels crashed the OpenCL compiler (SIGSEGV"),
            std::string::npos)
      << p.err;
  EXPECT_NE(p.err.find("nothing was run"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(out)) << "a refused run made " << out;

  Proc k = run_strata("run " + cfg.string() + " --keep-going --out " + out.string());
  EXPECT_EQ(k.status, 1) << k.out << k.err;
  EXPECT_NE(row(k.out, "first").find("ok"), std::string::npos) << k.out;
  EXPECT_NE(row(k.out, "third").find("ok"), std::string::npos) << k.out;
  EXPECT_NE(row(k.out, "mid").find("build crashed (SIGSEGV)"), std::string::npos) << k.out;
  EXPECT_TRUE(fs::exists(out / "first.json"));
  EXPECT_TRUE(fs::exists(out / "third.json"));
  EXPECT_FALSE(fs::exists(out / "mid.json"));

  Proc c = run_strata("check " + cfg.string());
  EXPECT_EQ(c.status, 2) << c.out << c.err;
  EXPECT_NE(c.err.find("job 'mid': building its kernels crashed the OpenCL compiler (SIGSEGV"),
            std::string::npos)
      << c.err;
}

TEST_F(Isolation, AHungBuildIsEndedByTheTimeLimit) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") +
                                       job("mid", "x[0]", "time_limit = 2") +
                                       job("third", "x[0] + x[1]"));
  BuildFault fault("mid:hang");
  double took = 0;
  Proc k = wait_at_most(
      start_strata("run " + cfg.string() + " --keep-going --out " + out.string(), dir), 30, &took);
  EXPECT_EQ(k.status, 1) << k.out << k.err;
  EXPECT_LT(took, 10.0);  // the 2 s limit, the 2 s grace, and three small builds
  EXPECT_NE(row(k.out, "mid").find("build timed out"), std::string::npos) << k.out;
  EXPECT_NE(row(k.out, "first").find("ok"), std::string::npos) << k.out;
  EXPECT_NE(row(k.out, "third").find("ok"), std::string::npos) << k.out;
  EXPECT_NE(k.err.find("job 'mid': building its kernels ran past its time limit of 2 s"),
            std::string::npos)
      << k.err;
  EXPECT_TRUE(fs::exists(out / "third.json"));

  // --time-limit bounds the build as the key does; without --keep-going
  // nothing runs.
  write("c.toml", job("first", "x[0] * x[1]") + job("mid", "x[0]") + job("third", "x[0] + x[1]"));
  fs::remove_all(out);
  Proc r = wait_at_most(
      start_strata("run " + cfg.string() + " --time-limit 1 --out " + out.string(), dir), 60);
  EXPECT_EQ(r.status, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("time limit of 1 s"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));

  write("c.toml", job("first", "x[0] * x[1]") + job("mid", "x[0]", "time_limit = 2") +
                      job("third", "x[0] + x[1]"));
  Proc c = wait_at_most(start_strata("check " + cfg.string(), dir), 60);
  EXPECT_EQ(c.status, 2) << c.out << c.err;
  EXPECT_NE(c.err.find("job 'mid': building its kernels ran past its time limit of 2 s"),
            std::string::npos)
      << c.err;
}

TEST_F(Isolation, AnIllegalInstructionCrashesOnlyItsJob) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") +
                                       job("ill", "__asm__(\\\"ud2\\\"); return x[0];") +
                                       job("third", "x[0] + x[1]"));
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(row(p.out, "ill").find("crashed (SIGILL)"), std::string::npos) << p.out << p.err;
  EXPECT_NE(row(p.out, "first").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "third").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("illegal instruction"), std::string::npos) << p.err;
}

// Builds the kernels of cfg's jobs into the program cache, with no time
// limit: a job's limit bounds its build too, and a cold compile on a busy
// machine outlasts a limit meant for the run.
void build_first(const fs::path& cfg, const std::string& text) {
  const std::string saved = read_text(cfg);
  std::ofstream(cfg) << text;
  ASSERT_EQ(run_strata("check " + cfg.string()).status, 0);
  std::ofstream(cfg) << saved;
}

TEST_F(Isolation, AnEndlessIntegrandTimesOutAndTheJobsAfterItRun) {
  const auto cfg = write("c.toml", job("endless", kEndless, "time_limit = 0.5") +
                                       job("after", "x[0] + x[1]"));
  build_first(cfg, job("endless", kEndless) + job("after", "x[0] + x[1]"));
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(row(p.out, "endless").find("timed out"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "after").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("time limit of 0.5 s"), std::string::npos) << p.err;
  EXPECT_TRUE(fs::exists(out / "after.json"));
}

TEST_F(Isolation, ATimeLimitStopsAJobWithItsCheckpointAndARerunResumes) {
  // The limit is run policy: a rerun with another one resumes the same job.
  const std::string long_job = strata::test::kLongJob;
  const auto cfg = write("long.toml", long_job + "time_limit = 0.3\n");
  build_first(cfg, long_job);
  Proc p = run_strata("run " + cfg.string() + " --checkpoint-every 0.05 --out " + out.string());
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(p.err.find("long: timed out (time limit 0.3 s) at batch"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("run the same command again to resume"), std::string::npos) << p.err;
  EXPECT_TRUE(fs::exists(checkpoint_path(out, "long")));
  EXPECT_FALSE(fs::exists(out / "long.json"));

  write("long.toml", long_job + "time_limit = 600\n");
  Proc r = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("resuming from its checkpoint"), std::string::npos) << r.out;
  EXPECT_EQ(read_json(out / "long.json")["resumes"], 1);
}

TEST_F(Isolation, OneSigtermStopsAnEndlessIntegrandWithin143) {
  const auto cfg = write("c.toml", job("first", "x[0]") + job("endless", kEndless));
  Child c = start_strata("run " + cfg.string() + " --out " + out.string(), dir);
  ASSERT_TRUE(wait_for_path(out / "first.json", 60)) << read_text(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));  // into the endless launch
  ::kill(c.pid, SIGTERM);
  double took = 0;
  Proc p = wait_at_most(c, 20, &took);
  EXPECT_EQ(p.status, 143) << p.out << p.err;
  EXPECT_LT(took, 8.0);
  EXPECT_NE(row(p.out, "endless").find("interrupted"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("did not stop within"), std::string::npos) << p.err;
}

TEST_F(Isolation, AJobThatFinishesAfterTheSignalCameExitsZero) {
  // A long batch, then a last one of 2^21 samples: tens of milliseconds,
  // under the quarter second a launch is sized to. The checkpoint that says
  // batch 0 is done is saved after the launch that ended it, while the next
  // one, already in flight, holds all the rest of the job. The loop merges
  // what is in flight when it stops, so a signal from then on cannot leave
  // anything to resume: the job finishes, and the run has nothing left to
  // resume.
  const auto cfg = write("two.toml", R"toml([[job]]
name = "two"
dims = 3
integrand = "real s = 0; for (int i = 0; i < 4; ++i) s += sin(x[0] * i + x[1]) * x[2]; return s;"
samples = 35_651_584
batch = 33_554_432
sampler = "plain"
precision = "single"
)toml");
  const fs::path ck = checkpoint_path(out, "two");
  // A loaded machine may finish the last launch before this process looks:
  // then that attempt shows nothing, and the run is tried again afresh.
  for (int attempt = 0; attempt < 10; ++attempt) {
    Child c = start_strata("run " + cfg.string() +
                               " --restart --checkpoint-every 0.000001 --out " + out.string(),
                           dir);
    bool seen = false;
    const auto until = Clock::now() + std::chrono::seconds(120);
    while (!seen && Clock::now() < until && !fs::exists(out / "two.json")) {
      try {
        if (fs::exists(ck)) seen = read_checkpoint(ck).next_batch == 1;
      } catch (const std::exception&) {
        // Being replaced: read it again.
      }
      if (!seen) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    }
    if (seen) ::kill(c.pid, SIGTERM);
    Proc p = wait_at_most(c, 120);
    if (!seen) {
      fs::remove_all(out);
      continue;
    }
    EXPECT_EQ(p.status, 0) << p.out << p.err;
    EXPECT_TRUE(fs::exists(out / "two.json"));
    EXPECT_FALSE(fs::exists(ck));
    return;
  }
  FAIL() << "never saw the checkpoint after the first batch in 10 runs";
}

TEST_F(Isolation, ASecondRunOfAJobIntoTheSameOutDirIsRefusedNamingThePid) {
  const auto cfg = write("long.toml", strata::test::kLongJob);
  Child c = start_strata("run " + cfg.string() + " --checkpoint-every 0.01 --out " + out.string(),
                         dir);
  ASSERT_TRUE(wait_for_path(checkpoint_path(out, "long"), 60)) << read_text(c.err);
  Proc second = run_strata("run " + cfg.string() + " --out " + out.string());
  ::kill(c.pid, SIGKILL);
  wait_at_most(c, 20);
  EXPECT_EQ(second.status, 2) << second.err;
  EXPECT_NE(second.err.find("pid " + std::to_string(c.pid)), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("long.lock"), std::string::npos) << second.err;
  EXPECT_EQ(second.out.find("long: "), std::string::npos) << second.out;
  // The holder died: its lock went with it, and a rerun goes on.
  Proc third = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(third.status, 0) << third.err;
  EXPECT_FALSE(fs::exists(out / "long.lock"));
}

TEST_F(Isolation, RefusedRunsCreateNoOutDir) {
  const auto vegas = write("v.toml", job("v", "x[0]", "sampler = \"vegas\""));
  const auto target = write("t.toml", job("t", "x[0]", "target_rel_error = 0.01"));
  const auto bad = write("b.toml", job("b", "x[0] +* 1"));
  const auto wrong = write("w.toml", job("w", "x[0]", "time_limit = -1"));
  for (const std::string& args :
       {"run " + vegas.string() + " --shard 0/2", "run " + target.string() + " --shard 1/2",
        "run " + bad.string(), "run " + wrong.string(), "run " + vegas.string() + " --time-limit 0"}) {
    Proc p = run_strata(args + " --out " + out.string());
    EXPECT_EQ(p.status, 2) << args << "\n" << p.err;
    EXPECT_FALSE(fs::exists(out)) << args << ": made " << out;
  }
}

TEST_F(Isolation, TimeLimitMustBePositiveAndIsNotPartOfTheHash) {
  const auto cfg = write("w.toml", job("w", "x[0]", "time_limit = -1") +
                                       job("s", "x[0]", "time_limit = \"long\""));
  Proc p = run_strata("check " + cfg.string());
  EXPECT_EQ(p.status, 2);
  EXPECT_NE(p.err.find(cfg.string() + ":6: job[0].time_limit: must be a finite number of seconds"),
            std::string::npos)
      << p.err;
  EXPECT_NE(p.err.find("job[1].time_limit"), std::string::npos) << p.err;

  std::vector<ConfigIssue> issues;
  const auto with = parse_config(job("j", "x[0]", "time_limit = 5"), "a.toml", {}, issues);
  const auto without = parse_config(job("j", "x[0]"), "a.toml", {}, issues);
  ASSERT_TRUE(issues.empty());
  ASSERT_EQ(with.size(), 1u);
  EXPECT_EQ(with[0].time_limit, 5.0);
  EXPECT_EQ(with[0].hash(), without[0].hash());
}

TEST_F(Isolation, TheWriteProbeLeavesAUsersFileAlone) {
  fs::create_directories(out);
  std::ofstream(out / ".strata-write-test") << "mine\n";
  const auto cfg = write("c.toml", job("a", "x[0]"));
  Proc p = run_strata("run " + cfg.string() + " --out " + out.string());
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_EQ(read_text(out / ".strata-write-test"), "mine\n");
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_EQ(e.path().filename().string().find(".strata-write-test-"), std::string::npos)
        << e.path();
}

TEST_F(Isolation, AnInterruptedVegasJobShowsNoEstimateInTheSummary) {
  const auto cfg = write("c.toml", job("first", "x[0]") + R"toml([[job]]
name = "v"
dims = 4
integrand = "exp(-50 * (x[0] - 0.5) * (x[0] - 0.5)) * x[1] * x[2] * x[3]"
samples = 2e9
sampler = "vegas"
)toml");
  Child c = start_strata("run " + cfg.string() + " --out " + out.string(), dir);
  ASSERT_TRUE(wait_for_path(out / "first.json", 60)) << read_text(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ::kill(c.pid, SIGINT);
  Proc p = wait_at_most(c, 20);
  EXPECT_EQ(p.status, 130) << p.err;
  const std::string r = row(p.out, "v");
  EXPECT_NE(r.find("interrupted"), std::string::npos) << p.out;
  EXPECT_EQ(r.find("0 ± 0"), std::string::npos) << r;
  EXPECT_NE(r.find(" - "), std::string::npos) << r;
}

TEST_F(Isolation, NoIsolationRunsInTheProcess) {
  const auto cfg = write("c.toml", job("a", "x[0]"));
  Proc p = run_strata("run " + cfg.string() + " --no-isolation --out " + out.string());
  EXPECT_EQ(p.status, 0) << p.err;
  EXPECT_TRUE(fs::exists(out / "a.json"));
  Proc c = run_strata("check " + cfg.string() + " --no-isolation");
  EXPECT_EQ(c.status, 0) << c.err;
  EXPECT_NE(c.out.find("a: ok"), std::string::npos) << c.out;
}

// strata sweep is isolated as run is: a crashing sweep fails alone, the
// sweeps before and after it are written, and nothing of it is.
TEST_F(Isolation, ASweepWhoseKernelCrashesFailsAloneAndTheOthersAreWritten) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") + job("wild", kRead) +
                                       job("third", "x[0] + x[1]"));
  Proc p = [&] {
    SegvStaysASignal segv;
    return run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --out " + out.string());
  }();
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(p.out.find("first: sweep -> "), std::string::npos) << p.out;
  EXPECT_NE(p.out.find("third: sweep -> "), std::string::npos) << p.out;
  for (const char* ext : {".csv", ".json", ".svg"}) {
    EXPECT_TRUE(fs::exists(out / (std::string("first.sweep") + ext))) << ext;
    EXPECT_TRUE(fs::exists(out / (std::string("third.sweep") + ext))) << ext;
    EXPECT_FALSE(fs::exists(out / (std::string("wild.sweep") + ext))) << ext;
  }
  EXPECT_NE(row(p.out, "wild").find("crashed (SIGSEGV)"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "first").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("job 'wild' crashed"), std::string::npos) << p.err;
  EXPECT_NE(p.err.find("nothing of its sweep was written"), std::string::npos) << p.err;

  // The same sweep in one process goes down with it.
  fs::remove_all(out);
  Proc one = [&] {
    SegvStaysASignal segv;
    return run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --no-isolation --out " +
                      out.string());
  }();
  EXPECT_NE(one.status, 0);
  EXPECT_FALSE(fs::exists(out / "third.sweep.json"));
}

TEST_F(Isolation, ASweepBuildCrashRunsNothingOrWithKeepGoingTheOthers) {
  const auto cfg = write("c.toml", job("first", "x[0] * x[1]") + job("mid", "x[0]"));
  BuildFault fault("mid:crash");
  Proc p = run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --out " + out.string());
  EXPECT_EQ(p.status, 2) << p.out << p.err;
  EXPECT_NE(p.err.find("job 'mid': building its kernels crashed the OpenCL compiler (SIGSEGV"),
            std::string::npos)
      << p.err;
  EXPECT_FALSE(fs::exists(out)) << "a refused sweep made " << out;
  Proc k = run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --keep-going --out " +
                      out.string());
  EXPECT_EQ(k.status, 1) << k.out << k.err;
  EXPECT_NE(row(k.out, "mid").find("build crashed (SIGSEGV)"), std::string::npos) << k.out;
  EXPECT_TRUE(fs::exists(out / "first.sweep.json"));
  EXPECT_FALSE(fs::exists(out / "mid.sweep.json"));
}

TEST_F(Isolation, AnEndlessSweepTimesOutAndTheSweepsAfterItRun) {
  const auto cfg = write("c.toml", job("endless", kEndless, "time_limit = 0.5") +
                                       job("after", "x[0] + x[1]"));
  build_first(cfg, job("endless", kEndless) + job("after", "x[0] + x[1]"));
  double took = 0;
  Proc p = wait_at_most(
      start_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --out " + out.string(), dir), 60,
      &took);
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  EXPECT_NE(row(p.out, "endless").find("timed out"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "after").find("ok"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("time limit of 0.5 s"), std::string::npos) << p.err;
  EXPECT_TRUE(fs::exists(out / "after.sweep.json"));
  EXPECT_FALSE(fs::exists(out / "endless.sweep.json"));
}

// A slow sweep stops at the launch a signal comes in (not at its worker's
// kill after the grace): nothing of it is written, the rest are not run.
TEST_F(Isolation, ASignalStopsASweepWithinALaunchAndWritesNothingOfIt) {
  const std::string slow =
      "real s = 0; for (int i = 0; i < 20000; ++i) s += sin(x[0] * i); return s;";
  const auto cfg = write("c.toml", job("first", "x[0]") + job("slow", slow) + job("last", "x[0]"));
  Child c = start_strata("sweep " + cfg.string() + " --samples 1e4,1e8 --out " + out.string(), dir);
  ASSERT_TRUE(wait_for_path(out / "first.sweep.json", 60)) << read_text(c.err);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the slow sweep
  ::kill(c.pid, SIGINT);
  double took = 0;
  Proc p = wait_at_most(c, 30, &took);
  EXPECT_EQ(p.status, 130) << p.out << p.err;
  EXPECT_LT(took, 5.0);  // a launch is sized to a quarter second
  EXPECT_NE(row(p.out, "slow").find("interrupted"), std::string::npos) << p.out;
  EXPECT_NE(row(p.out, "last").find("not run"), std::string::npos) << p.out;
  EXPECT_NE(p.err.find("slow: interrupted; nothing of its sweep was written"), std::string::npos)
      << p.err;
  EXPECT_EQ(p.err.find("did not stop within"), std::string::npos) << p.err;
  EXPECT_FALSE(fs::exists(out / "slow.sweep.json"));
  EXPECT_FALSE(fs::exists(out / "last.sweep.json"));
}

TEST_F(Isolation, ASecondSweepOfAJobIntoTheSameOutDirIsRefusedNamingThePid) {
  const std::string slow =
      "real s = 0; for (int i = 0; i < 20000; ++i) s += sin(x[0] * i); return s;";
  const auto cfg = write("c.toml", job("slow", slow));
  Child c = start_strata("sweep " + cfg.string() + " --samples 1e4,1e8 --out " + out.string(), dir);
  ASSERT_TRUE(wait_for_path(out / "slow.lock", 60)) << read_text(c.err);
  Proc second = run_strata("sweep " + cfg.string() + " --samples 1e3,1e4 --out " + out.string());
  Proc run = run_strata("run " + cfg.string() + " --out " + out.string());
  ::kill(c.pid, SIGKILL);
  wait_at_most(c, 20);
  EXPECT_EQ(second.status, 2) << second.err;
  EXPECT_NE(second.err.find("pid " + std::to_string(c.pid)), std::string::npos) << second.err;
  EXPECT_NE(second.err.find("slow.lock"), std::string::npos) << second.err;
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_FALSE(fs::exists(out / "slow.sweep.json"));
  EXPECT_FALSE(fs::exists(out / "slow.json"));
}

}  // namespace
