#include "cli/summary.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <ostream>

#include "cli/request.hpp"
#include "core/interrupt.hpp"

namespace strata {
namespace {

std::string cell(const JobReport& r, int col) {
  char buf[96];
  switch (col) {
    case 0:
      return r.name;
    case 1:
      return r.status;
    case 2:
      if (!std::isfinite(r.estimate)) return "-";
      std::snprintf(buf, sizeof buf, "%.10g ± %.3g", r.estimate, r.standard_error);
      return buf;
    case 3:
      return std::to_string(r.samples);
    default:
      if (r.status != "ok" && r.status != "interrupted" && r.status != "timed out") return "-";
      std::snprintf(buf, sizeof buf, "%.3f", r.seconds);
      return buf;
  }
}

// Display width: "±" is one column but two bytes.
std::size_t width(const std::string& s) {
  std::size_t w = 0;
  for (unsigned char c : s) w += (c & 0xc0) != 0x80;
  return w;
}

}  // namespace

void print_summary(std::ostream& out, const std::vector<JobReport>& reports) {
  const char* heads[] = {"job", "status", "estimate ± stderr", "samples", "seconds"};
  constexpr int kCols = 5;
  std::size_t w[kCols];
  for (int c = 0; c < kCols; ++c) {
    w[c] = width(heads[c]);
    for (const auto& r : reports) w[c] = std::max(w[c], width(cell(r, c)));
  }
  auto row = [&](auto get) {
    for (int c = 0; c < kCols; ++c) {
      const std::string s = get(c);
      const std::string pad(w[c] - width(s), ' ');
      // Numbers line up on the right, words on the left.
      out << (c >= 3 ? pad + s : s + (c + 1 < kCols ? pad : "")) << (c + 1 < kCols ? "  " : "\n");
    }
  };
  row([&](int c) { return std::string(heads[c]); });
  std::size_t ok = 0;
  double seconds = 0;
  for (const auto& r : reports) {
    row([&](int c) { return cell(r, c); });
    ok += r.status == "ok";
    seconds += r.status == "ok" ? r.seconds : 0;
  }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.3f", seconds);
  out << ok << " of " << reports.size() << " job" << (reports.size() == 1 ? "" : "s") << " ok, "
      << buf << " s of sampling\n";
}

int batch_exit_status(const std::vector<JobReport>& reports, bool all_ok) {
  bool left = false;
  for (const auto& r : reports) left = left || r.status == "interrupted" || r.status == "not run";
  if (interrupt_signal() && left) return interrupt_exit_status();
  return all_ok ? kExitOk : kExitJobFailed;
}

}  // namespace strata
