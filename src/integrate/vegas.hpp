#pragma once
// The host side of VEGAS+ (G. P. Lepage, "Adaptive multidimensional
// integration: VEGAS enhanced", J. Comput. Phys. 439 (2021) 110386; the map
// is the one of Lepage, J. Comput. Phys. 27 (1978) 192): the adaptive map, the
// hypercubes of its adaptive stratification and their sample allocation, and
// the weighted average of iterations. Pure functions of doubles in a fixed
// order, so a seed reproduces every iteration's grid and allocation bit for
// bit. kernels/integrate/vegas.cl draws the samples.
#include <cstdint>
#include <string>
#include <vector>

#include "kernels/common/shared.h"
#include "strata/config.hpp"

namespace strata {

// A separable map of the unit cube onto itself: on each axis, `bins`
// intervals that y in [0, 1) visits with equal probability. y in interval i
// maps linearly into [edge_i, edge_i+1), with Jacobian bins * (edge_i+1 -
// edge_i); the density of x is the inverse, and each sample is f(x) J(y).
class VegasMap {
 public:
  VegasMap(int dims, int bins);  // evenly spaced
  int dims() const { return dims_; }
  int bins() const { return bins_; }
  // dims rows of bins + 1 edges, from 0 to 1.
  const std::vector<double>& edges() const { return edges_; }
  double edge(int d, int i) const { return edges_[static_cast<std::size_t>(d) * (bins_ + 1) + i]; }
  // Moves the edges so that each interval holds an equal share of the
  // training data `hist` (dims rows of bins sums of (f J)^2 weights): each
  // row is smoothed over neighbours, normalized to d_i, and damped to
  // ((1 - d_i) / -ln d_i)^alpha, the 1978 paper's rule, which keeps a noisy
  // histogram from collapsing the grid. A row with no weight is left alone.
  // Then no interval is left wider than kVegasMaxWidthRatio times a
  // neighbour (cap_neighbour_ratio).
  void refine(const std::vector<double>& hist, double alpha);
  // The map as kernels/integrate/vegas.cl reads it: per axis and interval, one word
  // holding the interval's lower edge (low 32 bits) and width (high 32
  // bits) in units of kVegasEdgeUnit, so that one load per axis finds both.
  // Edges rounded to the unit keep the map continuous and onto [0, 1], so
  // the estimate stays unbiased; an interval narrower than the unit
  // becomes empty and its samples weigh 0.
  std::vector<std::uint64_t> packed() const;
  // Moves axis d's edges to equal steps of the cumulative weight r (bins
  // values, one per current interval, spread evenly inside it).
  void rebin_axis(int d, const std::vector<double>& r);
  // Cuts axis d's intervals that are more than about K times as wide as a
  // neighbour into narrower ones, taking the intervals from the rest.
  void cap_neighbour_ratio(int d, double K);
  // Each edge moved back towards `old`'s (a map of the same intervals) by
  // the share `keep`: the two maps' edges mixed, which keeps them in order.
  void blend(const VegasMap& old, double keep);

 private:
  int dims_, bins_;
  std::vector<double> edges_;
};

// The most an interval of a refined map may be wider than its neighbour.
// Where f ends inside an interval (a discontinuity), the rule of equal
// (f J)^2 sees that end only through the rare samples that land on it, so
// an interval that also covers the zero beyond stays wide, its sliver of f
// is sampled far more thinly than its neighbour, iterations mostly miss it,
// and their errors are too small. Capped, the sliver is sampled at 1/64 of
// its neighbour's density or more, while peaks keep steep maps (their
// tails' intervals may still grow 64 times at each step).
// docs/SAMPLERS.md (vegas) has the figures.
constexpr double kVegasMaxWidthRatio = 64;

// The resolution of the packed map: 2^-31, so that one interval can span
// the whole axis within 32 bits.
constexpr double kVegasEdgeUnit = STRATA_VEGAS_EDGE_UNIT;

// The density of `tabulated` importance sampling: per axis, the pilot's
// histogram `hist` (dims rows of bins sums of |f|, over equal intervals)
// mixed with a share `floor` of the uniform density, so that nothing the
// pilot missed has zero density, and cut at its quantiles into bins
// intervals of equal probability. Sampled through the map, x has a
// separable piecewise-constant density.
VegasMap tabulated_map(int dims, int bins, const std::vector<double>& hist, double floor);

// The adaptive stratification: the y cube cut into per_axis^dims equal
// hypercubes, as many as allow kVegasPerHypercube samples to each on
// average (but no more than kMaxVegasHypercubes): two, the fewest that give
// a hypercube a variance, since depth of stratification is worth more than
// room to move samples. per_axis and the map's bins are kept commensurate
// (one divides the other), so that no hypercube straddles an interval edge,
// where the Jacobian jumps; with more hypercubes than intervals, each lies
// inside one interval per axis and the map trains on the hypercubes'
// variances. docs/SAMPLERS.md (vegas) has the reasons and the figures.
constexpr std::uint64_t kVegasPerHypercube = 2;
constexpr std::uint64_t kMaxVegasHypercubes = std::uint64_t{1} << 20;
constexpr int kDefaultVegasBins = 256;
struct VegasHypercubes {
  int per_axis = 1;
  std::uint64_t hypercubes = 1;
  // Axes cut into per_axis strata: all of them, except in so many
  // dimensions that not even 2 per axis fit, where the first log2(n / 2)
  // axes get 2 each (so that an iteration still has many hypercubes, and
  // many work-items).
  int axes = 0;
};
// The most hypercubes per axis n samples allow in `dims` dimensions.
int most_vegas_per_axis(std::uint64_t n, int dims);
// When the averaged iterations' hypercubes lie inside the map's intervals
// and the warm-up's hypercubes per axis are fewer than those intervals but
// at least this many, the intervals are cut to the warm-up's hypercubes
// (vegas_bins, deep_vegas_bins): below it, such a map would be too coarse.
constexpr int kVegasDeepCubes = 16;
// The map's intervals per axis for deeply stratified warm-up iterations
// (at most mw hypercubes per axis, and m in the averaged ones): b from
// min(mw, kDefaultVegasBins) down to half that, so that both kinds of
// iteration cut each interval into whole hypercubes; of those, the largest
// that leaves the averaged iterations within 1% of the most hypercubes per
// axis any of them allows, since those carry the estimate.
int deep_vegas_bins(int mw, int m);
// A step in f: where the map trains on each sample's (f J)^2 (intervals
// finer than the hypercubes), the intervals gather where f^2 is large, and
// never at an edge where f drops to nothing, which stratification leaves
// as the variance (the straddling hypercubes). Trained on the hypercubes'
// variances instead, they gather at the step. vegas_step_axis looks at a
// uniform map's training data (dims rows of bins sums) for an edge with
// kVegasStepRun intervals on one side that are alike (within a factor
// kVegasStepEven of each other) and carry weight (their mean at least
// kVegasStepWeight of the axis' mean), and as many on the other that hold
// at most kVegasStepRatio of the least of them, with the interval where f
// steps between the two or not: f (squared) falls by that much at one
// point, and is smooth before it. Alike, so that the lucky
// samples of a narrow peak (intervals that one sample made heavy beside
// ones that no sample hit) are no step. It returns the first axis with
// one, or -1.
constexpr int kVegasStepRun = 4;
constexpr double kVegasStepEven = 3;
constexpr double kVegasStepWeight = 0.1;
constexpr double kVegasStepRatio = 1e-3;
int vegas_step_axis(const std::vector<double>& hist, int dims, int bins);
// A warm-up with a step finds its map on as many intervals as its own
// hypercubes per axis (deep_vegas_bins), when those are at least this
// many: fewer intervals cannot follow f where it is smooth (in 5 or more
// dimensions at 2^22 samples, the (f J)^2 map does better; docs/SAMPLERS.md).
constexpr int kVegasStepCubes = 12;
// Trained on hypercube variances, a map overshoots: the intervals that
// straddle the step hold most of the variance, refining moves the edges
// there by more than the step's own place is known, and the next
// iteration's error can be ten times the one before's. Each refinement
// then keeps this share of the edges it refines (VegasMap::blend), which
// holds the iterations' errors steady (docs/SAMPLERS.md).
constexpr double kVegasStepKeep = 0.3;
// The map's intervals per axis to aim for: kDefaultVegasBins up to 5
// dimensions, 5/dims of it beyond (160 in 8): in more dimensions an
// interval's training data is noisier and wants more samples
// (docs/SAMPLERS.md, the map, has the figures).
int vegas_bins_target(int dims);
// The map's intervals per axis when the config sets none, for averaged
// iterations of n samples: vegas_bins_target, or a multiple of the
// hypercubes per axis below it.
int default_vegas_bins(std::uint64_t n, int dims);
// The hypercubes of an iteration of n samples on a map of `bins` intervals:
// the most per axis that n allows and that is commensurate with bins (see
// VegasHypercubes::axes for many dimensions); bins 0 is the uniform map,
// which leaves them free.
VegasHypercubes plan_vegas_hypercubes(std::uint64_t n, int dims, int bins);

// Whether an iteration of n samples over H hypercubes allocates them by
// the sigmas of the one before: only if at least a third of its samples are
// spare (n >= 3H): with fewer, moving them gains less than the sigmas and
// the allocation cost (docs/SAMPLERS.md has the figures).
constexpr std::uint64_t kVegasAdaptFrom = 3;
inline bool vegas_adapts(std::uint64_t n, std::uint64_t H) { return n >= kVegasAdaptFrom * H; }
// Samples per hypercube for one iteration of n: 2 to each, and the other n -
// 2H in proportion to sigma_h^beta (Lepage 2021, section 3; beta = 1 is
// Neyman's optimal allocation, less damps the noise of small-sample sigmas).
// Cumulative rounding makes them sum to n exactly. With no sigmas (the first
// iteration), or none above 0, the allocation is even.
std::vector<std::uint32_t> allocate_vegas(std::uint64_t n, std::uint64_t hypercubes,
                                          const std::vector<double>& sigma, double beta);

// An adaptive iteration's layout for kernels/integrate/vegas.cl, which puts a
// hypercube in each lane of a group of W: the hypercubes by count, largest
// first (a stable counting sort, so the order is a function of the counts
// alone), so that a group's lanes have about equal work; the groups, each
// the position in `order` of its first hypercube, with the top bit set
// when that hypercube fills all lanes alone (when it has 2W samples or
// more and its group would leave more than a quarter of the lanes' draws
// idle; otherwise the group is the W hypercubes from there); and parts,
// whole groups of at least part_samples samples (the last may have fewer),
// as their first groups and the end.
struct VegasLayout {
  std::vector<std::uint32_t> order, groups, part_first;
};
VegasLayout vegas_layout(const std::vector<std::uint32_t>& count, int W,
                         std::uint64_t part_samples);

// One iteration's estimate of the integral over the unit cube, from its
// hypercubes: sum_h mean_h / H, with variance sum_h var_h / (n_h H^2).
struct VegasIteration {
  double estimate = 0;
  double standard_error = 0;
  std::uint64_t samples = 0;  // drawn
  std::uint64_t nonfinite = 0;
};

// Whether averaged iteration `now` ran on a map that the refinement after
// `before` made worse: the averaged iterations have equal samples and
// hypercubes, so an error more than kVegasWorseMap above the one before's,
// on an estimate that agrees with it (within 3 combined sigma) and an
// error less than twice it, says so. (The map's rule, equal (f J)^2 per
// interval, is importance sampling's optimum, not the stratified
// estimator's.) An error that grows by more, or with an estimate that
// moves, is an iteration that drew what the one before missed (a peak
// being found), from which the map must go on learning. The map then goes
// back to the one before and is not refined again. Below the margin, the
// two are the same map within their noise.
constexpr double kVegasWorseMap = 0.05;
bool vegas_map_got_worse(const VegasIteration& before, const VegasIteration& now);

// Whether the warm-up shows that the map does not pay: every iteration on
// a trained map has an error within a factor kVegasUselessMap (in
// variance, either way) of the first's, on the uniform map, and an
// estimate that agrees with it (3 combined sigma); all have the warm-up's
// samples and hypercubes. (A map that pays does better at least once; a
// peak being found makes an error grow by far more, or moves the
// estimate.) The map then buys nothing that stratification does not, while
// keeping its intervals and the hypercubes commensurate can cost the
// hypercubes depth, so the averaged iterations run on the uniform map,
// stratified as deeply as their samples allow (uniform_vegas_hypercubes):
// the stratified sampler's estimator, with vegas's allocation.
constexpr double kVegasUselessMap = 1.5;
bool vegas_map_useless(const VegasIteration& first, const std::vector<VegasIteration>& trained);
// The hypercubes of an iteration of n samples on the uniform map: the most
// per axis n allows, with no intervals to be commensurate with.
VegasHypercubes uniform_vegas_hypercubes(std::uint64_t n, int dims);

// Sobol' nets instead of the averaged iterations (VegasPoints). The map's
// rule is importance sampling's optimum, and stratification with two
// samples to a hypercube takes the variance down as n^-(1 + 2/d) at best;
// a scrambled net takes that of a smooth integrand down as about n^-3
// (Owen), so on smooth integrands, and on peaks that the map flattens,
// nets through the map (or through none) have orders of magnitude less
// variance than any iteration. Where f steps or peaks off the map's axes,
// the VEGAS+ iterations win. So after the first averaged iteration that
// is done training the map (vegas_iterations_done_training) a probe of
// kVegasProbeNets nets through the map as that iteration left it, and as
// many through the uniform one, is set against that iteration at equal
// samples (the warm-up's last, on a map still converging, can be thousands
// of times worse than the averaged ones: a narrow 10-d peak).
// Nets take the rest of the averaged samples only when their variance per
// sample is below the iteration's by kVegasNetsMargin (the probe's
// variance rests on 31 degrees of freedom, and a net's error is
// heavy-tailed, so a few nets understate it more often than not), and
// their estimate agrees with the iteration's (3 combined sigma: nets that
// all missed a peak the map found have a tiny error about a wrong value).
// docs/SAMPLERS.md has the figures. (kVegasProbeNets and the nets' sizes
// are in strata/config.hpp, where a job's split of its samples reserves
// the probe's.)
constexpr std::uint64_t kVegasNets = 16;
// How far a refinement moved the map: the largest over the axes of the
// total variation distance between the two maps' densities of x (half the
// integral of |p_after - p_before|; 0 the same map, 1 disjoint). Nets
// freeze the map, and the iterations after them would go on training it:
// where an averaged iteration's refinement still moves the map by more
// than kVegasSettledMap, it has not settled, and no probe runs yet unless
// vegas_iterations_done_training finds them done otherwise. (On
// the narrow 10-d peaks of the tuning batteries the refinement moved an
// axis by about 0.2, and the iterations after it cut the variance a
// thousandfold; on every other integrand there by 0.003-0.022.)
double vegas_map_movement(const VegasMap& before, const VegasMap& after);
// Whether equal iterations show their map still improving: the last has a
// smaller relative error (sigma / |estimate|) than most of the (up to) three
// before it (relative, as an iteration that misses a narrow peak has a tiny
// estimate and a tiny error; one of those without a relative error, having
// found nothing, counts as larger), or one above kVegasLostError: its map
// has not found f yet (a 10-d peak's first iterations' estimates grow by
// orders of magnitude, each resting on its few largest samples, their
// relative errors near 1). False with fewer than two, or where the last has
// no finite nonzero relative error.
constexpr double kVegasLostError = 0.5;
bool vegas_still_improving(const std::vector<VegasIteration>& its);
constexpr double kVegasSettledMap = 0.05;
// Whether the averaged iterations are done training the map, so nets
// through it freeze nothing the iterations would still improve: the last
// refinement moved it by at most kVegasSettledMap, or the map is frozen (an
// iteration on a refined map did worse, kVegasWorseMap), or the last
// averaged iteration's error is no smaller than the one's before it (they
// have equal samples and hypercubes). A map trained on hypercube variances
// after a step moves by their noise, by more than kVegasSettledMap however
// long it trains, while its iterations no longer improve.
bool vegas_iterations_done_training(double movement, bool frozen, bool on_variances,
                                    const std::vector<VegasIteration>& averaged);
constexpr double kVegasNetsMargin = 4;
// `count` nets of `net` points each, net a power of two (each is then a
// whole (t, m, d)-net).
struct VegasNets {
  std::uint64_t net = 0, count = 0;
  std::uint64_t samples() const { return net * count; }
};
// The nets of n samples, at least `at_least` of them: the largest power of
// two that leaves that many, and as many nets of it as n holds (between
// at_least and twice it); none (count 0) when such a net would have fewer
// than kMinVegasNet points.
VegasNets plan_vegas_nets(std::uint64_t n, std::uint64_t at_least);
// Whether the probe chooses nets: the probe's variance per sample against
// that of the averaged iteration on the map the nets run through, `last`
// (its error, over the unit cube, at `last_samples`), and the
// probe's estimate and error against the iteration's (see above). Returns
// the gain (the iteration's variance per sample over the nets'), or 0 when
// the nets do not qualify.
double vegas_net_gain(const VegasIteration& last, std::uint64_t last_samples, double net_estimate,
                      double net_error, std::uint64_t net_samples);
// The reasons the nets' estimate (its error `error`, over the unit cube)
// should not be trusted, empty if none: an estimate that disagrees with the
// iteration before them, `last` (the last averaged one, or the warm-up's
// last), beyond 4 combined sigma (the nets, or the
// iteration, missed part of the integrand), samples that were NaN or Inf.
// No test of one net against the others: a scrambled net's error is
// heavy-tailed by nature (most nets near exact, a few far off), and the
// spread of the net means, which those few dominate, still gives an honest
// interval, since the mean's error is theirs too.
std::vector<std::string> vegas_net_doubts(double estimate, double error, const VegasIteration& last,
                                          std::uint64_t nonfinite);

// The inverse-variance weighted average of the iterations, and their
// chi^2 = sum (I_i - I)^2 / sigma_i^2 on k - 1 degrees of freedom.
struct VegasAverage {
  double estimate = 0;
  double standard_error = 0;
  double chi2 = 0;
  int dof = 0;
  double chi2_dof = 0;  // chi2 / dof; 0 with one iteration
  double q = 1;         // P(chi^2_dof >= chi2): small when the iterations disagree
};
VegasAverage average_iterations(const std::vector<VegasIteration>& its);

// The upper tail P(X >= x) of chi^2 with k degrees of freedom, by the
// Wilson-Hilferty cube-root normal approximation (good to about 0.005 from
// k = 2 on: enough to flag iterations that disagree).
double chi2_upper_tail(double x, int k);

// The reasons an average should not be trusted, empty if none: iterations
// that disagree (q below kVegasMinQ), one whose error stands out
// (kVegasMaxErrorSpread), too few iterations to tell, samples that were NaN
// or Inf.
constexpr double kVegasMinQ = 0.01;
// An averaged iteration whose error is more than this many times the
// median iteration's drew a rare large value that the others missed, so no
// error is to be trusted: the integrand has a heavy tail (a discontinuity
// the map straddles, a peak it has not found). The factor lies above the
// spread of equal iterations and below the error of one with a rare value
// (docs/SAMPLERS.md has both). Leading iterations whose error more than
// halves in the next are the map still converging, and are left out.
constexpr double kVegasMaxErrorSpread = 5;
std::vector<std::string> vegas_doubts(const VegasAverage& a,
                                      const std::vector<VegasIteration>& averaged);

}  // namespace strata
