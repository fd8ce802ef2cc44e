#pragma once
// How much work the next launch of a kernel gets: sized from the rate the
// launches before it ran at, so that each takes about kLaunchSeconds. A
// stop, a checkpoint or a progress report waits for the launches in flight,
// so their length is what bounds how soon any of these happen, whatever the
// integrand costs. A kind counts the work in its own units (an integral's
// chunks, a vegas iteration's parts, a render's samples per pixel), starts
// small and grows geometrically toward the target, never past its cap.
//
// Invariant: the size is always in [least, cap] (least >= 1), and a launch's size never
// changes a result's bits: every kind merges its work in one fixed order
// however launches split it.
#include <algorithm>
#include <cstdint>

namespace strata {

// Seconds a launch aims at, and the most it may grow by from one launch to
// the next (the rate of a small launch may understate a big one's).
constexpr double kLaunchSeconds = 0.25;
constexpr double kLaunchGrowth = 4;

// The size after `current`, given that a launch of `units` just took
// `seconds`: units / seconds * target, at most kLaunchGrowth * current and
// within [least, cap] (least: what keeps the device busy). A launch much
// smaller than `current` (the piece that finishes a range) says little of
// the rate beside its overhead, and leaves the size as it is; a launch that
// took no measurable time grows it by kLaunchGrowth.
inline std::uint64_t next_launch_size(std::uint64_t current, std::uint64_t units, double seconds,
                                      std::uint64_t least, std::uint64_t cap,
                                      double target = kLaunchSeconds) {
  cap = std::max<std::uint64_t>(cap, 1);
  least = std::clamp<std::uint64_t>(least, 1, cap);
  current = std::clamp(current, least, cap);
  const double grown = static_cast<double>(current) * kLaunchGrowth;
  if (units == 0 || static_cast<double>(units) * kLaunchGrowth < static_cast<double>(current))
    return current;
  double want = seconds > 0 ? static_cast<double>(units) * (target / seconds) : grown;
  want = std::min(want, grown);
  if (!(want >= static_cast<double>(least))) return least;  // NaN too
  if (want >= static_cast<double>(cap)) return cap;
  return static_cast<std::uint64_t>(want);
}

// The running size of one run's launches, from `first`, within [least, cap].
class LaunchPacer {
 public:
  LaunchPacer(std::uint64_t first, std::uint64_t least, std::uint64_t cap,
              double target = kLaunchSeconds)
      : cap_(std::max<std::uint64_t>(cap, 1)),
        least_(std::clamp<std::uint64_t>(least, 1, cap_)),
        size_(std::clamp(first, least_, cap_)),
        target_(target) {}
  // Units for the next launch.
  std::uint64_t size() const { return size_; }
  std::uint64_t cap() const { return cap_; }
  // A launch of `units` took `seconds` of the device's time.
  void measured(std::uint64_t units, double seconds) {
    size_ = next_launch_size(size_, units, seconds, least_, cap_, target_);
  }

 private:
  std::uint64_t cap_, least_, size_;
  double target_;
};

}  // namespace strata
