// Parameter grids (Grid): one program, every point its own integral, each
// within 4 sigma of its closed form with honest errors; common random
// numbers make a point the very integral a job of its values alone gives,
// and a finite difference's error far smaller; split and resumed runs give
// the bits of one.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "core/exact_json.hpp"
#include "integrate/grid_job.hpp"
#include "run/kinds.hpp"
#include "test_support.hpp"

namespace strata {
namespace {

// int_0^1 exp(-a x) dx = (1 - e^-a) / a, in 2 dimensions (times the
// second axis's int_0^1 (1 + b x1) dx = 1 + b / 2).
double exact(double a, double b = 0) { return (1 - std::exp(-a)) / a * (1 + b / 2); }

Job grid_job(const std::string& sampler, const std::string& grid, int seed,
             std::uint64_t samples = 1 << 18, const std::string& extra = "") {
  std::ostringstream s;
  s << "[[job]]\nname = \"g\"\ndims = 2\nintegrand = \"exp(-a * x[0]) * (1 + b * x[1])\"\n"
    << "samples = " << samples << "\nsampler = \"" << sampler << "\"\nseed = " << seed << "\n"
    << extra << "[job.grid]\n"
    << grid;
  return test::job_from_toml(s.str());
}

// Runs a prepared job's batches [first, end) into r.
void run_range(PreparedJob& pj, Reduction& r, std::uint64_t first, std::uint64_t end) {
  const std::uint64_t next = pj.run(first, end, r, {});
  ASSERT_EQ(next, std::min(end, pj.batches()));
}

GridEstimates run_grid(const Job& job) {
  const Result res = test::run_whole(job);
  EXPECT_TRUE(res.complete);
  EXPECT_TRUE(res.grid);
  return *res.grid;
}

void expect_same_bits(const Estimate& a, const Estimate& b, const std::string& what) {
  EXPECT_EQ(double_bits(a.estimate), double_bits(b.estimate)) << what;
  EXPECT_EQ(double_bits(a.standard_error), double_bits(b.standard_error)) << what;
  EXPECT_EQ(a.used, b.used) << what;
}

TEST(Grid, EveryPointIsWithinFourSigmaOfItsClosedForm) {
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Job job = grid_job(sampler, "a = [0.5, 1, 2, 4, 8]\nb = \"0:1:+0.5\"\n", 1);
    ASSERT_EQ(job.integral().grid.size(), 15u);
    const GridEstimates g = run_grid(job);
    ASSERT_EQ(g.points.size(), 15u);
    for (std::size_t p = 0; p < g.points.size(); ++p) {
      // Names sorted (a, b), the last fastest.
      const auto& v = job.integral().grid.points[p];
      EXPECT_EQ(v[0], (std::vector<double>{0.5, 1, 2, 4, 8})[p / 3]);
      EXPECT_EQ(v[1], 0.5 * static_cast<double>(p % 3));
      EXPECT_EQ(g.points[p].used, job.integral().grid.point_samples) << sampler << " point " << p;
      EXPECT_LT(test::z_score(g.points[p], exact(v[0], v[1])), 4)
          << sampler << " point " << p << ": " << g.points[p].estimate << " vs "
          << exact(v[0], v[1]);
    }
  }
}

TEST(Grid, ErrorsAreHonestAtEveryPoint) {
  // Over 32 seeds, each point's mean z^2 in [0.5, 1.6] (test_support.hpp's
  // bounds), and across the points as one pool.
  const int K = 32;
  for (const char* sampler : {"plain", "stratified"}) {
    std::vector<double> z2(4, 0);
    for (int seed = 1; seed <= K; ++seed) {
      const Job job = grid_job(sampler, "a = [0.5, 2, 5, 12]\nb = [1]\n", seed, 1 << 16);
      const GridEstimates g = run_grid(job);
      for (std::size_t p = 0; p < 4; ++p) {
        const double z = (g.points[p].estimate - exact(job.integral().grid.points[p][0], 1)) /
                         g.points[p].standard_error;
        z2[p] += z * z / K;
      }
    }
    for (std::size_t p = 0; p < 4; ++p) {
      EXPECT_GT(z2[p], 0.5) << sampler << " point " << p;
      EXPECT_LT(z2[p], 1.6) << sampler << " point " << p;
    }
  }
}

TEST(Grid, WithCommonRandomNumbersAPointIsItsOwnJobBitForBit) {
  // Every point draws the same samples as a job of its values alone (the
  // same indices, streams and scrambles): the grid changes no number.
  for (const char* sampler : {"plain", "stratified", "latin", "sobol"}) {
    const Job job = grid_job(sampler, "a = [0.5, 3]\nb = [0, 2]\n", 7, 1 << 17,
                             "common_random_numbers = true\n");
    const GridEstimates g = run_grid(job);
    for (std::size_t p = 0; p < 4; ++p) {
      const auto& v = job.integral().grid.points[p];
      std::ostringstream s;
      s << "[[job]]\nname = \"g\"\ndims = 2\nintegrand = \"exp(-a * x[0]) * (1 + b * x[1])\"\n"
        << "samples = " << (1 << 17) << "\nsampler = \"" << sampler << "\"\nseed = 7\n"
        << "params = { a = " << v[0] << ", b = " << v[1] << " }\n";
      Job alone = test::job_from_toml(s.str());
      // The grid's values are reals; an integer in params would be an int.
      for (auto& p : alone.integral().params) p.is_integer = false;
      expect_same_bits(g.points[p], test::integrate(alone),
                       std::string(sampler) + " point " + std::to_string(p));
    }
  }
}

TEST(Grid, CommonRandomNumbersShrinkAFiniteDifferencesError) {
  // d/da of int exp(-a x) at a = 1 from the points a = 1 and 1.01: over 16
  // seeds, the spread of the difference with common random numbers is at
  // least ten times smaller than with independent points.
  double spread[2] = {0, 0};
  for (int crn = 0; crn < 2; ++crn) {
    std::vector<double> d;
    for (int seed = 1; seed <= 16; ++seed) {
      const Job job = grid_job("stratified", "a = [1, 1.01]\nb = [1]\n", seed, 1 << 16,
                               crn ? "common_random_numbers = true\n" : "");
      const GridEstimates g = run_grid(job);
      d.push_back(g.points[1].estimate - g.points[0].estimate);
    }
    double mean = 0, ss = 0;
    for (double x : d) mean += x / d.size();
    for (double x : d) ss += (x - mean) * (x - mean);
    spread[crn] = std::sqrt(ss / (d.size() - 1));
  }
  EXPECT_GT(spread[0], 10 * spread[1]) << "independent " << spread[0] << ", common "
                                       << spread[1];
}

TEST(Grid, SplitAndResumedRunsGiveTheBitsOfOneRun) {
  for (const char* sampler : {"plain", "sobol"}) {
    const Job job = grid_job(sampler, "a = [1, 2, 3]\nb = [0, 1]\n", 3, 100000, "batch = 10000\n");
    const GridEstimates whole = run_grid(job);
    auto pj = prepare_job(test::device(), test::cache(), job);
    pj->warm_up();
    ASSERT_EQ(pj->batches(), 6u * 10);
    // Cuts inside a point and at a point's end; the state saved and
    // restored at each, as a checkpoint would.
    std::unique_ptr<Reduction> r = pj->start();
    std::uint64_t at = 0;
    for (std::uint64_t cut : {std::uint64_t{7}, std::uint64_t{10}, std::uint64_t{33},
                              std::uint64_t{60}}) {
      run_range(*pj, *r, at, cut);
      at = cut;
      r = pj->restore(r->save());
      EXPECT_EQ(r->merged(), cut);
    }
    const Result res = pj->result(*r);
    ASSERT_TRUE(res.grid);
    for (std::size_t p = 0; p < whole.points.size(); ++p)
      expect_same_bits(res.grid->points[p], whole.points[p],
                       std::string(sampler) + " point " + std::to_string(p));
    // A saved state of another shape is refused.
    EXPECT_THROW(pj->restore(nlohmann::json::array()), std::runtime_error);
  }
}

TEST(Grid, WithATargetEachPointStopsOnItsOwn) {
  // Plain sampling of exp(-a x): the relative error per sample grows with
  // a, so the points stop after different numbers of batches, each at its
  // target; with common random numbers a point stops where a job of its
  // values alone with the same target does, to the bit.
  const std::string extra =
      "batch = 4096\ntarget_rel_error = 2e-3\ncommon_random_numbers = true\n";
  const Job job = grid_job("plain", "a = [0.5, 4, 32]\nb = [0]\n", 9, 1 << 22, extra);
  const GridEstimates g = run_grid(job);
  ASSERT_EQ(g.converged.size(), 3u);
  for (std::size_t p = 0; p < 3; ++p) {
    EXPECT_TRUE(g.converged[p]) << "point " << p;
    EXPECT_LE(g.points[p].standard_error, 2e-3 * std::abs(g.points[p].estimate)) << "point " << p;
    EXPECT_LT(test::z_score(g.points[p], exact(job.integral().grid.points[p][0])), 4);
    EXPECT_LT(g.points[p].used, 1u << 22) << "point " << p;
  }
  EXPECT_LT(g.points[0].used, g.points[1].used);
  EXPECT_LT(g.points[1].used, g.points[2].used);
  std::ostringstream s;
  s << "[[job]]\nname = \"g\"\ndims = 2\nintegrand = \"exp(-a * x[0]) * (1 + b * x[1])\"\n"
    << "samples = " << (1 << 22) << "\nsampler = \"plain\"\nseed = 9\nbatch = 4096\n"
    << "target_rel_error = 2e-3\nparams = { a = 4.0, b = 0.0 }\n";
  const Job alone = test::job_from_toml(s.str());
  auto pj = prepare_job(test::device(), test::cache(), alone);
  pj->warm_up();
  auto r = pj->start();
  BatchHooks stop;
  stop.batch = [&](std::uint64_t, const BatchRecord&, const Reduction& red) {
    return pj->target_met(red);
  };
  pj->run(0, pj->batches(), *r, stop);
  expect_same_bits(g.points[1], pj->result(*r).estimate, "point 1");
  // Split and resumed, it stops at the same batches with the same bits.
  auto gj = prepare_job(test::device(), test::cache(), job);
  gj->warm_up();
  std::unique_ptr<Reduction> red = gj->start();
  const std::uint64_t per = (1u << 22) / 4096;
  std::uint64_t at = 0;
  for (std::uint64_t cut : {std::uint64_t{5}, per + 3, 2 * per + 40, 3 * per}) {
    at = gj->run(at, cut, *red, {});
    red = gj->restore(red->save());
  }
  EXPECT_EQ(at, 3 * per);
  const Result res = gj->result(*red);
  EXPECT_TRUE(res.complete);
  EXPECT_TRUE(res.converged);
  for (std::size_t p = 0; p < 3; ++p)
    expect_same_bits(res.grid->points[p], g.points[p], "split point " + std::to_string(p));
}

}  // namespace
}  // namespace strata
