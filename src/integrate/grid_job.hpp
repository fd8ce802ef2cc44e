#pragma once
// A grid job (Grid): the integral at every point of a parameter grid, from
// one program. Its batches are every point's batches in turn, the first
// point's first; a launch covers as many of them as the launch pacer sizes
// it for, across points, and each batch merges into its point's tally. So
// checkpoints, resumes and shards split a grid where they split any run of
// batches, to the same bits.
#include <memory>
#include <nlohmann/json.hpp>
#include <vector>

#include "cl/device.hpp"
#include "core/kind.hpp"
#include "core/reducer.hpp"
#include "core/tallies.hpp"
#include "integrate/integrator.hpp"

namespace strata {

// One integral's Tallies per point (one Reducer, or one per component);
// batch b of the grid is batch b % B of point b / B (B the point's
// batches), and batches merge in order. A point's saved state is its
// reducer's (one component) or its Tallies' (several).
class GridReduction : public Reduction {
 public:
  GridReduction(const Job& job, std::size_t points, std::uint64_t point_batches);
  // Throws std::runtime_error on a saved state of another shape.
  static GridReduction restore(const Job& job, const nlohmann::json& saved, std::size_t points,
                               std::uint64_t point_batches);

  std::uint64_t merged() const override;
  // A record replayed in order from the grid's first batch (merge).
  void add(const BatchRecord& record) override;
  // Batch b of the grid (a shard's first is not the grid's).
  void add_batch(std::uint64_t b, const BatchRecord& record);
  nlohmann::json save() const override;
  std::unique_ptr<Reduction> clone() const override;

  const Tallies& operator[](std::size_t i) const { return points_[i]; }
  std::size_t size() const { return points_.size(); }

 private:
  std::vector<Tallies> points_;
  std::uint64_t point_batches_;
};

// Device-free, for replaying records (merge): a grid job's reduction, and
// its result (an estimate per point) without provenance.
std::unique_ptr<Reduction> grid_reduction(const Job& job);
Result grid_result(const Job& job, const Reduction& r);

std::unique_ptr<PreparedJob> make_grid_job(Device& device, IntegrateBuild build,
                                           std::size_t work_group_size);

}  // namespace strata
