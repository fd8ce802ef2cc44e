#include "sphere_mesh.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <stdexcept>
#include <string>

namespace strata::test {

Mesh uv_sphere(double radius, std::size_t min_triangles) {
  std::uint32_t n = 2;
  while (4ull * n * (n - 1) < min_triangles) ++n;
  const std::uint32_t segments = 2 * n;
  Mesh m;
  auto add = [&](double theta, double phi) {
    m.positions.push_back({static_cast<float>(radius * std::sin(theta) * std::cos(phi)),
                           static_cast<float>(radius * std::sin(theta) * std::sin(phi)),
                           static_cast<float>(radius * std::cos(theta))});
  };
  // Vertex 0 is the north pole, then rings 1 .. n-1 of `segments` vertices
  // each, then the south pole.
  add(0, 0);
  for (std::uint32_t i = 1; i < n; ++i)
    for (std::uint32_t j = 0; j < segments; ++j)
      add(std::numbers::pi * i / n, 2 * std::numbers::pi * j / segments);
  add(std::numbers::pi, 0);
  const std::uint32_t south = static_cast<std::uint32_t>(m.positions.size() - 1);
  auto at = [&](std::uint32_t ring, std::uint32_t j) {
    return 1 + (ring - 1) * segments + j % segments;
  };
  // With phi increasing counter-clockwise seen from +z, (upper, lower,
  // lower-next) turns counter-clockwise seen from outside.
  for (std::uint32_t j = 0; j < segments; ++j) m.triangles.push_back({0, at(1, j), at(1, j + 1)});
  for (std::uint32_t i = 1; i + 1 < n; ++i) {
    for (std::uint32_t j = 0; j < segments; ++j) {
      m.triangles.push_back({at(i, j), at(i + 1, j), at(i + 1, j + 1)});
      m.triangles.push_back({at(i, j), at(i + 1, j + 1), at(i, j + 1)});
    }
  }
  for (std::uint32_t j = 0; j < segments; ++j)
    m.triangles.push_back({at(n - 1, j), south, at(n - 1, j + 1)});
  return m;
}

void write_obj(const Mesh& mesh, const std::filesystem::path& path) {
  std::ofstream out(path, std::ios::binary);
  if (!out) throw std::runtime_error("cannot write " + path.string());
  char buf[64];
  auto put = [&](float x) {
    // to_chars without a precision gives the shortest text that reads back
    // as x.
    auto r = std::to_chars(buf, buf + sizeof buf, x);
    out << ' ';
    out.write(buf, r.ptr - buf);
  };
  for (const auto& p : mesh.positions) {
    out << 'v';
    for (float x : p) put(x);
    out << '\n';
  }
  for (const auto& t : mesh.triangles)
    out << "f " << t[0] + 1 << ' ' << t[1] + 1 << ' ' << t[2] + 1 << '\n';
  out.close();
  if (!out) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace strata::test
