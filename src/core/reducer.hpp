#pragma once
// Merges batch moments, in batch order, into an estimate with an honest
// standard error. Two accumulators run side by side:
//  - `samples`: every sample's moments (Chan merge of the batches' own
//    moments); gives the estimate and, for i.i.d. samplers, the variance.
//  - `batches`: each batch's mean as one point weighted by its sample count;
//    gives the error of samplers whose samples are not independent
//    (stratified), whose within-batch spread overstates the error.
// With equal batches of size B and b batches, the between-batch estimate is
// stderr^2 = sum_b B (m_b - m)^2 / (N (b - 1)), the textbook variance of the
// batch means divided by b.
#include <cstdint>

#include "strata/job.hpp"
#include "strata/result.hpp"
#include "core/moments.hpp"

namespace strata {


// The 97.5% quantile of Student's t with `dof` degrees of freedom.
double t975(double dof);

// Everything a Reducer holds: saved in checkpoints, so that a resumed run
// goes on merging from exactly where the interrupted one stopped.
struct ReducerState {
  Moments samples, batches;
  std::uint64_t nonfinite = 0;
  std::uint64_t count = 0;     // batches added
  std::uint64_t nonempty = 0;  // batches with at least one finite sample
  std::uint64_t attempts = 0;  // rejection: candidates drawn
};

class Reducer {
 public:
  Reducer() = default;
  explicit Reducer(const ReducerState& s) : s_(s) {}

  void add_batch(const Moments& m, std::uint64_t nonfinite, std::uint64_t attempts = 0);
  // `volume` scales the unit-cube mean to the integral over the domain.
  Estimate finish(Sampler sampler, double volume) const;

  const ReducerState& state() const { return s_; }

 private:
  ReducerState s_;
};

}  // namespace strata
