#pragma once
// A job: the plain, fully resolved description of one [[job]] table, with
// every default filled in. Everything downstream (kernel source, plan, result)
// is a function of a Job, and its hash names it in results and caches.
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace strata {

enum class Sampler { Plain, Stratified };
enum class Precision { Single, Double };

const char* to_string(Sampler s);
const char* to_string(Precision p);

// A named constant visible to the integrand.
struct Param {
  std::string name;
  bool is_integer = false;
  std::int64_t integer = 0;
  double real = 0;
};

struct Job {
  // Where it came from, for messages and for the integrand's #line.
  std::string file;
  int line = 0;            // line of the [[job]] header
  int index = 0;           // position among the file's [[job]] tables
  int integrand_line = 0;  // line where the integrand text starts
  int integrand_column = 1;

  std::string name;
  std::string type = "integrate";
  int dims = 1;
  std::vector<double> lower, upper;
  std::string integrand;
  std::vector<Param> params;  // sorted by name
  std::uint64_t samples = 0;
  std::uint64_t batch = 0;
  Sampler sampler = Sampler::Stratified;
  std::uint64_t seed = 1;
  Precision precision = Precision::Double;
  std::optional<double> exact;

  std::uint64_t batches() const { return (samples + batch - 1) / batch; }
  double volume() const;
  bool unit_box() const;
  // The RNG stream of this job: a hash of its name, so adding or reordering
  // jobs in a config never changes another job's numbers.
  std::uint32_t stream() const;
  // Canonical description of everything that determines the numbers.
  nlohmann::json resolved() const;
  std::string hash() const;  // 16 hex digits of a hash of resolved()
};

}  // namespace strata
