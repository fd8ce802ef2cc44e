#pragma once
// What one batch of a job contributed to each of its tallies (one for an
// integral; a render's passes carry none, its shards split pixels): the records that
// partial (sharded) results carry, so that replaying them in batch order is
// exactly the reduction an unsharded run does.
#include <cstdint>
#include <vector>

#include "core/moments.hpp"

namespace strata {

struct TallyRecord {
  Moments moments;
  std::uint64_t nonfinite = 0;
  std::uint64_t attempts = 0;  // rejection: candidates drawn
};

struct BatchRecord {
  std::vector<TallyRecord> tallies;
  // A vector-valued integral's plain batch with covariance: the co-moments
  // of its samples' pairs of components (core/comoments.hpp); else empty.
  std::vector<double> cross;
};

}  // namespace strata
