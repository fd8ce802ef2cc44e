// `strata compare`: one job with every sampler on an analytic integral,
// the table and its JSON twin, which rows it runs and in what order, how it
// picks the job, rows a sampler refuses or a kernel crashes, a signal, and
// that it writes nothing.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>
#include <thread>

#include "cli_support.hpp"

namespace {

using namespace strata::test;

// ∫ exp(x0) x1 over [0,1]^2 = (e - 1) / 2: smooth, so every sampler beats
// plain, and stratified by far.
const double kExact = 0.8591409142295225;
const std::string kJob = R"toml([[job]]
name = "e2"
dims = 2
integrand = "exp(x[0]) * x[1]"
samples = 1e6
exact = 0.8591409142295225
)toml";

const std::vector<std::string> kAll = {"plain", "stratified", "latin", "sobol", "vegas"};

// A row of the table, split at its blanks (a row that did not finish keeps
// its words in `rest`).
struct TableRow {
  bool best = false;
  std::vector<std::string> cells;  // sampler, samples, estimate, ...
  std::string rest;                // after the sampler
};

// The table's rows: the lines after the header line (the one that names the
// columns), up to the footnote.
std::vector<TableRow> table_rows(const std::string& out) {
  std::vector<TableRow> rows;
  std::istringstream in(out);
  std::string line;
  bool in_table = false;
  while (std::getline(in, line)) {
    if (!in_table) {
      in_table =
          line.find("sampler") != std::string::npos && line.find("efficiency") != std::string::npos;
      continue;
    }
    if (line.rfind("* most efficient", 0) == 0) break;
    TableRow r;
    std::istringstream ls(line);
    std::string c;
    while (ls >> c) r.cells.push_back(c);
    if (!r.cells.empty() && r.cells[0] == "*") {
      r.best = true;
      r.cells.erase(r.cells.begin());
    }
    if (r.cells.empty()) continue;
    const std::size_t at = line.find(r.cells[0]) + r.cells[0].size();
    r.rest = line.substr(line.find_first_not_of(' ', at));
    rows.push_back(r);
  }
  return rows;
}

std::string fmt(const char* f, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::vector<std::string> samplers_of(const nlohmann::json& rows) {
  std::vector<std::string> s;
  for (const auto& r : rows) s.push_back(r["sampler"]);
  return s;
}

std::size_t entries(const fs::path& d) {
  return static_cast<std::size_t>(
      std::distance(fs::directory_iterator(d), fs::directory_iterator{}));
}

using Compare = Cli;

// Every sampler on the analytic job: each estimate within 4 sigma of the
// exact value, plain's efficiency 1 and stratified's far above, the most
// efficient row starred, and the JSON the table's numbers in full. Each row
// has the bits `strata run --sampler` gives (whose sigmas the device tests
// hold to their spread over seeds), so the table compares the runs a user
// would make. Nothing is written, in the out dir or the working directory.
TEST_F(Compare, EverySamplerOnAnAnalyticJob) {
  const fs::path cfg = write("e2.toml", kJob);
  const fs::path cwd = dir / "cwd";
  fs::create_directories(cwd);
  Proc t = run_strata_in(cwd, "compare " + cfg.string() + " --seed 5");
  ASSERT_EQ(t.status, 0) << t.out << t.err;
  Proc j = run_strata_in(cwd, "compare " + cfg.string() + " --seed 5 --json");
  ASSERT_EQ(j.status, 0) << j.err;
  EXPECT_EQ(entries(cwd), 0u) << "compare wrote into its working directory";
  EXPECT_FALSE(fs::exists(cwd / "results"));
  EXPECT_NE(t.out.find("e2 (" + cfg.string() + "): 1000000 samples, seed 5, double precision"),
            std::string::npos)
      << t.out;

  const nlohmann::json rows = nlohmann::json::parse(j.out);  // stdout is the JSON alone
  ASSERT_TRUE(rows.is_array());
  ASSERT_EQ(samplers_of(rows), kAll);
  const std::vector<TableRow> table = table_rows(t.out);
  ASSERT_EQ(table.size(), kAll.size()) << t.out;
  std::size_t best = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const auto& r = rows[i];
    const std::string s = r["sampler"];
    EXPECT_EQ(r["status"], "ok") << s << ": " << r;
    EXPECT_TRUE(r["why"].is_null());
    const double est = r["estimate"], se = r["stderr"];
    EXPECT_GT(se, 0) << s;
    EXPECT_LT(std::abs(est - kExact), 4 * se) << s;
    EXPECT_DOUBLE_EQ(r["error"].get<double>(), est - kExact) << s;
    EXPECT_DOUBLE_EQ(r["error_sigmas"].get<double>(), (est - kExact) / se) << s;
    EXPECT_GT(r["seconds"].get<double>(), 0) << s;
    EXPECT_EQ(r["reliable"], true) << s;
    EXPECT_EQ(r["chi2_dof"].is_number(), s == "vegas") << s;
    // Every sampler draws the job's samples, but for whole batches: sobol's
    // are powers of two, 30 of 2^15.
    EXPECT_EQ(r["samples"], s == "sobol" ? 983040 : 1000000) << s;
    best += r["best"].get<bool>();

    // The table says the same, rounded; the runs differ in their seconds
    // alone, so the efficiencies are compared as the JSON has them.
    const TableRow& row = table[i];
    ASSERT_EQ(row.cells.size(), 9u) << row.rest;
    EXPECT_EQ(row.cells[0], s);
    EXPECT_EQ(row.cells[1], std::to_string(r["samples"].get<std::uint64_t>()));
    EXPECT_EQ(row.cells[2], fmt("%.10g", est));
    EXPECT_EQ(row.cells[3], fmt("%.3g", se));
    EXPECT_EQ(row.cells[6], s == "vegas" ? fmt("%.2f", r["chi2_dof"].get<double>()) : "-");
    EXPECT_EQ(row.cells[7], "yes");
    EXPECT_EQ(row.cells[8], fmt("%+.2f", (est - kExact) / se));
  }
  EXPECT_EQ(best, 1u);
  EXPECT_EQ(rows[0]["efficiency"], 1.0);
  EXPECT_EQ(table[0].cells[5], "1.00");
  EXPECT_GT(rows[1]["efficiency"].get<double>(), 100) << rows[1];
  EXPECT_GT(std::stod(table[1].cells[5]), 100) << table[1].rest;
  // The star is on the row of the largest 1 / (stderr^2 seconds), in both.
  std::size_t top = 0;
  for (std::size_t i = 0; i < rows.size(); ++i)
    if (rows[i]["efficiency"].get<double>() > rows[top]["efficiency"].get<double>()) top = i;
  EXPECT_TRUE(rows[top]["best"].get<bool>()) << rows;
  std::size_t starred = 0;
  for (const TableRow& r : table) starred += r.best;
  EXPECT_EQ(starred, 1u) << t.out;
  EXPECT_NE(t.out.find("* most efficient"), std::string::npos) << t.out;

  for (std::size_t i = 0; i < rows.size(); ++i) {
    const std::string s = rows[i]["sampler"];
    const fs::path o = dir / ("run-" + s);
    Proc r =
        run_strata("run " + cfg.string() + " -q --seed 5 --sampler " + s + " --out " + o.string());
    ASSERT_EQ(r.status, 0) << r.err;
    const auto res = read_json(o / "e2.json");
    EXPECT_EQ(rows[i]["estimate"], res["estimate"]) << s;
    EXPECT_EQ(rows[i]["stderr"], res["stderr"]) << s;
    EXPECT_EQ(rows[i]["samples"], res["samples"]) << s;
  }
}

// --sampler picks the rows, in its order; without plain there is nothing
// to be efficient against, but the best row is still starred.
TEST_F(Compare, SamplerSubsetInItsOrder) {
  const fs::path cfg = write("e2.toml", kJob);
  Proc p = run_strata("compare " + cfg.string() + " --samples 1e5 --sampler sobol,plain --json");
  ASSERT_EQ(p.status, 0) << p.err;
  const auto rows = nlohmann::json::parse(p.out);
  EXPECT_EQ(samplers_of(rows), (std::vector<std::string>{"sobol", "plain"}));
  EXPECT_EQ(rows[1]["efficiency"], 1.0);
  EXPECT_GT(rows[0]["efficiency"].get<double>(), 1);
  EXPECT_EQ(rows[1]["samples"], 100000);

  Proc q = run_strata("compare " + cfg.string() + " --samples 1e5 --sampler vegas,stratified");
  ASSERT_EQ(q.status, 0) << q.err;
  const auto table = table_rows(q.out);
  ASSERT_EQ(table.size(), 2u) << q.out;
  EXPECT_EQ(table[0].cells[0], "vegas");
  EXPECT_EQ(table[1].cells[0], "stratified");
  for (const TableRow& r : table) EXPECT_EQ(r.cells[5], "-") << r.rest;
  EXPECT_NE(table[0].best, table[1].best) << q.out;

  // One row alone is no comparison: nothing is starred.
  Proc one = run_strata("compare " + cfg.string() + " --samples 1e5 --sampler latin --json");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_EQ(nlohmann::json::parse(one.out)[0]["best"], false);

  Proc bad = run_strata("compare " + cfg.string() + " --sampler plain,simplex");
  EXPECT_EQ(bad.status, 2);
  EXPECT_NE(bad.err.find("unknown sampler 'simplex'"), std::string::npos) << bad.err;
}

// The configs' only integrate job, or the one --job names; a render job is
// refused, as are several jobs with none named. Each refusal exits 2 and
// prints nothing on stdout.
TEST_F(Compare, JobSelectionAndItsErrors) {
  const fs::path cornell = fs::path(STRATA_SOURCE_DIR) / "configs" / "cornell.toml";
  const fs::path e2 = write("e2.toml", kJob);
  Proc only = run_strata("compare " + cornell.string() + " " + e2.string() +
                         " --samples 1e4 --sampler plain --json");
  ASSERT_EQ(only.status, 0) << only.err;
  EXPECT_EQ(nlohmann::json::parse(only.out).size(), 1u);

  const fs::path two = write("two.toml", kJob + R"toml(
[[job]]
name = "cubic"
dims = 1
integrand = "x[0] * x[0] * x[0]"
samples = 1e4
exact = 0.25
)toml");
  Proc none = run_strata("compare " + two.string() + " --json");
  EXPECT_EQ(none.status, 2);
  EXPECT_EQ(none.out, "");
  EXPECT_NE(none.err.find("the configs hold 2 integrate jobs; name the one to compare with --job: "
                          "e2, cubic; nothing was run"),
            std::string::npos)
      << none.err;

  Proc named = run_strata("compare " + two.string() + " --job cubic --sampler plain,stratified");
  ASSERT_EQ(named.status, 0) << named.err;
  EXPECT_NE(named.out.find("cubic ("), std::string::npos) << named.out;
  EXPECT_EQ(table_rows(named.out).size(), 2u) << named.out;

  Proc typo = run_strata("compare " + two.string() + " --job cubik");
  EXPECT_EQ(typo.status, 2);
  EXPECT_EQ(typo.out, "");
  EXPECT_NE(typo.err.find("--job: no job is named 'cubik' (did you mean 'cubic'?); the configs' "
                          "jobs are e2, cubic"),
            std::string::npos)
      << typo.err;

  Proc render = run_strata("compare " + cornell.string() + " " + e2.string() + " --job cornell");
  EXPECT_EQ(render.status, 2);
  EXPECT_EQ(render.out, "");
  EXPECT_NE(render.err.find("job 'cornell' is a render job: strata compare compares the samplers "
                            "of integrate jobs"),
            std::string::npos)
      << render.err;
  Proc renders = run_strata("compare " + cornell.string());
  EXPECT_EQ(renders.status, 2);
  EXPECT_NE(renders.err.find("the configs hold no integrate job"), std::string::npos)
      << renders.err;

  // A bad config runs nothing, as for run.
  const fs::path bad = write("bad.toml", kJob + "dimz = 3\n");
  Proc b = run_strata("compare " + bad.string());
  EXPECT_EQ(b.status, 2);
  EXPECT_EQ(b.out, "");
  EXPECT_NE(b.err.find("job[0].dimz"), std::string::npos) << b.err;
}

// A sampler the job cannot use is a row saying why (exit 0: that is the
// comparison's answer); when no sampler asked for can, nothing runs (exit 2).
TEST_F(Compare, ASamplerTheJobCannotUseIsARefusedRow) {
  const fs::path cfg = write("tab.toml", R"toml([[job]]
name = "peak"
dims = 2
integrand = "exp(-20 * ((x[0] - 0.5) * (x[0] - 0.5) + (x[1] - 0.5) * (x[1] - 0.5)))"
samples = 2e5
importance = { method = "tabulated" }
)toml");
  Proc t = run_strata("compare " + cfg.string());
  ASSERT_EQ(t.status, 0) << t.out << t.err;
  const auto table = table_rows(t.out);
  ASSERT_EQ(table.size(), 5u) << t.out;
  EXPECT_EQ(table[4].cells[0], "vegas");
  EXPECT_EQ(table[4].rest.rfind("refused: tabulated importance does not compose with vegas", 0), 0u)
      << table[4].rest;
  for (std::size_t i = 0; i < 4; ++i) EXPECT_EQ(table[i].cells.size(), 8u) << table[i].rest;

  Proc j = run_strata("compare " + cfg.string() + " --json");
  ASSERT_EQ(j.status, 0) << j.err;
  const auto rows = nlohmann::json::parse(j.out);
  EXPECT_EQ(rows[4]["status"], "refused");
  EXPECT_NE(rows[4]["why"].get<std::string>().find("does not compose with vegas"),
            std::string::npos);
  for (const char* k : {"samples", "estimate", "stderr", "seconds", "efficiency", "reliable"})
    EXPECT_TRUE(rows[4][k].is_null()) << k;
  EXPECT_TRUE(rows[4]["error"].is_null()) << "no exact: no error";
  EXPECT_TRUE(rows[0]["error"].is_null()) << "no exact: no error";

  Proc only = run_strata("compare " + cfg.string() + " --sampler vegas --json");
  EXPECT_EQ(only.status, 2);
  EXPECT_EQ(only.out, "");
  EXPECT_NE(only.err.find("job 'peak' with sampler vegas: refused: tabulated importance"),
            std::string::npos)
      << only.err;
  EXPECT_NE(only.err.find("no sampler can run job 'peak'; nothing was run"), std::string::npos)
      << only.err;
}

// Each sampler is one item of the isolated worker: a kernel that crashes
// (here only latin's, through the sampler the kernel source names) or a
// build that crashes fails its row alone, and the others run (exit 1).
TEST_F(Compare, ACrashFailsOnlyItsRow) {
  const fs::path cfg = write("wild.toml", R"toml([[job]]
name = "wild"
dims = 2
samples = 1e5
exact = 0.25
integrand = """
#if STRATA_SAMPLER == STRATA_SAMPLER_LATIN
  return x[(int)(x[0] * 1e9)];
#else
  return x[0] * x[1];
#endif
"""
)toml");
  Proc p = [&] {
    SegvStaysASignal segv;
    return run_strata("compare " + cfg.string() + " --json");
  }();
  EXPECT_EQ(p.status, 1) << p.err;
  const auto rows = nlohmann::json::parse(p.out);
  ASSERT_EQ(samplers_of(rows), kAll);
  for (const auto& r : rows)
    EXPECT_EQ(r["status"], r["sampler"] == "latin" ? "crashed (SIGSEGV)" : "ok") << r;
  EXPECT_NE(p.err.find("job 'wild [latin]' crashed"), std::string::npos) << p.err;

  const fs::path e2 = write("e2.toml", kJob);
  BuildFault fault("e2 [vegas]:crash");
  Proc b = run_strata("compare " + e2.string() + " --samples 1e5 --sampler plain,vegas,sobol");
  EXPECT_EQ(b.status, 1) << b.out << b.err;
  const auto table = table_rows(b.out);
  ASSERT_EQ(table.size(), 3u) << b.out;
  EXPECT_EQ(table[1].rest, "build crashed (SIGSEGV)");
  EXPECT_EQ(table[0].cells.size(), 9u);
  EXPECT_EQ(table[2].cells.size(), 9u);
}

// A result that is not a finite number fails its row with the cause, as it
// fails a run (here plain's alone, through the sampler the kernel source
// names); the other rows stand, with no plain row to be efficient against.
TEST_F(Compare, ANonFiniteResultFailsItsRow) {
  const fs::path cfg = write("big.toml", R"toml([[job]]
name = "big"
dims = 1
samples = 1e5
integrand = """
#if STRATA_SAMPLER == STRATA_SAMPLER_PLAIN
  return 1e200 * x[0];
#else
  return x[0];
#endif
"""
)toml");
  Proc p = run_strata("compare " + cfg.string() + " --sampler plain,stratified");
  EXPECT_EQ(p.status, 1) << p.out << p.err;
  const auto table = table_rows(p.out);
  ASSERT_EQ(table.size(), 2u) << p.out;
  EXPECT_EQ(table[0].rest.rfind("failed: the standard error is not a finite number: the "
                                "integrand's values reach ~",
                                0),
            0u)
      << table[0].rest;
  ASSERT_EQ(table[1].cells.size(), 8u) << table[1].rest;
  EXPECT_EQ(table[1].cells[5], "-");
  EXPECT_NE(p.err.find("job 'big [plain]' failed: the standard error is not a finite number"),
            std::string::npos)
      << p.err;
}

// A signal stops the sampler running (interrupted) and the rest are not
// run; the table (or the JSON) still comes, and the exit status is the
// signal's.
TEST_F(Compare, ASignalStopsItAndTheRestAreNotRun) {
  const fs::path cfg = write("slow.toml", R"toml([[job]]
name = "slow"
dims = 1
samples = 1e10
integrand = "real s = 0; for (int i = 0; i < 200; ++i) s += sin(x[0] * i); return s;"
)toml");
  // Built once, the kernels come from the disk cache, and the signal finds
  // plain sampling.
  Proc warm = run_strata("compare " + cfg.string() + " --samples 1e4 --sampler plain,stratified");
  ASSERT_EQ(warm.status, 0) << warm.err;
  for (const int sig : {SIGINT, SIGTERM}) {
    Proc p;
    // A loaded machine may still be building when the signal comes: then
    // nothing runs and nothing is printed, and it is tried again, later.
    for (int wait = 1; wait <= 16 && p.out.empty(); wait *= 2) {
      Child c = start_strata("compare " + cfg.string() + " --sampler plain,stratified --json", dir);
      std::this_thread::sleep_for(std::chrono::seconds(wait));
      ::kill(c.pid, sig);
      p = wait_at_most(c, 30);
      EXPECT_EQ(p.status, 128 + sig) << p.err;
    }
    ASSERT_FALSE(p.out.empty()) << p.err;
    const auto rows = nlohmann::json::parse(p.out);
    EXPECT_EQ(rows[0]["status"], "interrupted") << rows;
    EXPECT_EQ(rows[1]["status"], "not run") << rows;
    EXPECT_TRUE(rows[0]["estimate"].is_null());
  }
}

// In one process the rows are the same bits.
TEST_F(Compare, NoIsolationGivesTheSameRows) {
  const fs::path cfg = write("e2.toml", kJob);
  const std::string args = "compare " + cfg.string() + " --samples 2e5 --json --precision single";
  Proc a = run_strata(args);
  Proc b = run_strata(args + " --no-isolation");
  ASSERT_EQ(a.status, 0) << a.err;
  ASSERT_EQ(b.status, 0) << b.err;
  const auto ra = nlohmann::json::parse(a.out), rb = nlohmann::json::parse(b.out);
  ASSERT_EQ(ra.size(), rb.size());
  for (std::size_t i = 0; i < ra.size(); ++i) {
    EXPECT_EQ(ra[i]["estimate"], rb[i]["estimate"]) << ra[i]["sampler"];
    EXPECT_EQ(ra[i]["stderr"], rb[i]["stderr"]) << ra[i]["sampler"];
  }
  // --precision replaces the config's: single-precision bits are not double's.
  Proc d = run_strata("compare " + cfg.string() + " --samples 2e5 --json");
  ASSERT_EQ(d.status, 0) << d.err;
  EXPECT_NE(nlohmann::json::parse(d.out)[0]["estimate"], ra[0]["estimate"]);
}

// Bad values are refused as run refuses them: exit 2, the reason, nothing
// on stdout.
TEST_F(Compare, BadArgumentsExitTwoAndRunNothing) {
  const fs::path cfg = write("e2.toml", kJob);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"--seed -5", "'-5' is not a seed"},
      {"--samples 9.3e18", "is more samples than strata takes"},
      {"--work-group-size 0", "is not a work-group size"},
      {"--time-limit inf", "--time-limit"},
      {"--time-limit 0", "--time-limit"},
      {"--precision half", "'half' is not a precision: give single or double"},
      {"--sampler ''", "name at least one sampler"},
      {"--out x", "--out"},
      {"--samples 10 --sampler vegas", "a vegas job needs at least 64 samples in each iteration"}};
  for (const auto& [args, says] : cases) {
    Proc p = run_strata("compare " + cfg.string() + " " + args);
    EXPECT_EQ(p.status, 2) << args << "\n" << p.err;
    EXPECT_EQ(p.out, "") << args;
    EXPECT_NE(p.err.find(says), std::string::npos) << args << "\n" << p.err;
  }
}

}  // namespace
