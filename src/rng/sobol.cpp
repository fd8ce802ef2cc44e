#include "rng/sobol.hpp"

#include <bit>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>

#include "rng/philox.hpp"

namespace strata {
namespace detail {
const std::map<std::string, std::string_view>& embedded_kernels();
}

namespace {

// Joe and Kuo's recurrence: with the primitive polynomial of degree s and
// inner coefficients a_1 .. a_{s-1}, m_k = 2 a_1 m_{k-1} ^ 4 a_2 m_{k-2} ^
// ... ^ 2^s m_{k-s} ^ m_{k-s} for k > s, and v_k = m_k / 2^k.
std::vector<SobolDirections> parse_directions(std::string_view text) {
  std::vector<SobolDirections> out;
  SobolDirections first{};
  for (int k = 0; k < kSobolBits; ++k) first[k] = 1u << (kSobolBits - 1 - k);
  out.push_back(first);
  std::istringstream in{std::string(text)};
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '#' || line[0] == 'd') continue;
    std::istringstream ls(line);
    unsigned d = 0, s = 0, a = 0;
    ls >> d >> s >> a;
    std::vector<std::uint64_t> m(kSobolBits + 1);
    for (unsigned k = 1; k <= s; ++k) ls >> m[k];
    if (!ls || d != out.size() + 1 || s < 1 || s > 31)
      throw std::logic_error("malformed Sobol' direction numbers at dimension " +
                             std::to_string(out.size() + 1));
    for (unsigned k = s + 1; k <= kSobolBits; ++k) {
      std::uint64_t v = m[k - s] ^ (m[k - s] << s);
      for (unsigned i = 1; i < s; ++i)
        if ((a >> (s - 1 - i)) & 1) v ^= m[k - i] << i;
      m[k] = v;
    }
    SobolDirections dir{};
    for (int k = 0; k < kSobolBits; ++k)
      dir[k] = static_cast<std::uint32_t>(m[k + 1] << (kSobolBits - 1 - k));
    out.push_back(dir);
    if (out.size() == kSobolMaxDims) break;
  }
  if (out.size() != kSobolMaxDims) throw std::logic_error("too few Sobol' direction numbers");
  return out;
}

// Row b of a lower-triangular random binary matrix as a mask over the input
// bits: output digit b (bit b of the 32-bit fraction) is its own input digit
// XOR a random combination of the more significant ones.
std::uint32_t matrix_row(std::uint32_t random, int b) {
  const std::uint32_t above = b == 31 ? 0u : ~0u << (b + 1);
  return (random & above) | (1u << b);
}

}  // namespace

const std::vector<SobolDirections>& sobol_directions() {
  static const std::vector<SobolDirections> dirs = [] {
    const auto& files = detail::embedded_kernels();
    auto it = files.find("new-joe-kuo-6.1024.txt");
    if (it == files.end()) throw std::logic_error("Sobol' direction numbers are not embedded");
    return parse_directions(it->second);
  }();
  return dirs;
}

int sobol_index_bits(std::uint64_t batch) { return batch <= 1 ? 0 : std::bit_width(batch - 1); }

void sobol_scramble(std::uint64_t seed, std::uint32_t stream, std::uint64_t batch, int dims,
                    int bits, std::vector<std::uint32_t>* out) {
  const auto& dirs = sobol_directions();
  const PhiloxKey key{static_cast<std::uint32_t>(seed), static_cast<std::uint32_t>(seed >> 32)};
  for (int d = 0; d < dims; ++d) {
    // 33 random words: 32 matrix rows and the shift. The counter's third
    // word has its top bit set, which no plain sample's block index has.
    std::uint32_t words[36];
    for (std::uint32_t c = 0; c < 9; ++c) {
      const PhiloxCounter ctr{static_cast<std::uint32_t>(batch),
                              static_cast<std::uint32_t>(batch >> 32),
                              0x80000000u | (static_cast<std::uint32_t>(d) << 4) | c, stream};
      const PhiloxCounter r = philox4x32_10(ctr, key);
      for (int i = 0; i < 4; ++i) words[4 * c + i] = r[i];
    }
    std::uint32_t rows[kSobolBits];
    for (int b = 0; b < kSobolBits; ++b) rows[b] = matrix_row(words[b], b);
    for (int k = 0; k < bits; ++k) {
      const std::uint32_t v = dirs[static_cast<std::size_t>(d)][static_cast<std::size_t>(k)];
      std::uint32_t s = 0;
      for (int b = 0; b < kSobolBits; ++b)
        s |= static_cast<std::uint32_t>(std::popcount(rows[b] & v) & 1) << b;
      out->push_back(s);
    }
    out->push_back(words[32]);
  }
}

}  // namespace strata
