#include "render/scene_data.hpp"

#include <array>
#include <cmath>
#include <cstring>
#include <numbers>
#include <stdexcept>

#include "kernels/common/shared.h"
#include "scene/mesh.hpp"

namespace strata {

static_assert(static_cast<int>(Material::Type::Diffuse) == STRATA_MATERIAL_DIFFUSE);
static_assert(static_cast<int>(Material::Type::Mirror) == STRATA_MATERIAL_MIRROR);
static_assert(static_cast<int>(Material::Type::Dielectric) == STRATA_MATERIAL_DIELECTRIC);

namespace {

using V = std::array<double, 3>;
V sub(const V& a, const V& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
V cross(const V& a, const V& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double dot(const V& a, const V& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
double length(const V& a) { return std::sqrt(dot(a, a)); }
V scaled(const V& a, double s) { return {a[0] * s, a[1] * s, a[2] * s}; }
V normalized(const V& a) { return scaled(a, 1 / length(a)); }

float as_float(std::int32_t i) {
  float f;
  static_assert(sizeof f == sizeof i);
  std::memcpy(&f, &i, sizeof f);
  return f;
}

struct Triangle {
  V v0, v1, v2;
  int shape;
};

// The object-space triangles of a rectangle or cube, wound so that their
// normals (e1 x e2) point out.
void quad(std::vector<Triangle>& out, const V& a, const V& b, const V& c, const V& d, int shape) {
  out.push_back({a, b, c, shape});
  out.push_back({a, c, d, shape});
}

void object_triangles(const Shape& s, int shape, std::vector<Triangle>& out) {
  switch (s.type) {
    case Shape::Type::Rectangle:
      quad(out, {-1, -1, 0}, {1, -1, 0}, {1, 1, 0}, {-1, 1, 0}, shape);
      break;
    case Shape::Type::Cube:
      quad(out, {-1, -1, 1}, {1, -1, 1}, {1, 1, 1}, {-1, 1, 1}, shape);      // +z
      quad(out, {1, -1, -1}, {-1, -1, -1}, {-1, 1, -1}, {1, 1, -1}, shape);  // -z
      quad(out, {1, -1, 1}, {1, -1, -1}, {1, 1, -1}, {1, 1, 1}, shape);      // +x
      quad(out, {-1, -1, -1}, {-1, -1, 1}, {-1, 1, 1}, {-1, 1, -1}, shape);  // -x
      quad(out, {-1, 1, 1}, {1, 1, 1}, {1, 1, -1}, {-1, 1, -1}, shape);      // +y
      quad(out, {-1, -1, -1}, {1, -1, -1}, {1, -1, 1}, {-1, -1, 1}, shape);  // -y
      break;
    case Shape::Type::Mesh: {
      if (!s.mesh) throw std::logic_error("a mesh shape without its mesh");
      const auto& P = s.mesh->positions;
      auto at = [&](std::uint32_t i) { return V{P[i][0], P[i][1], P[i][2]}; };
      for (const auto& t : s.mesh->triangles) out.push_back({at(t[0]), at(t[1]), at(t[2]), shape});
      break;
    }
    case Shape::Type::Sphere:
      break;
  }
}

// A triangle (a, b, c) and the next (a, c, d) of the same shape, with
// b + d = a + c: together the parallelogram a + u (b - a) + v (d - a),
// u and v in [0, 1].
bool parallelogram(const Triangle& s, const Triangle& t) {
  if (s.shape != t.shape || s.v0 != t.v0 || s.v2 != t.v1) return false;
  const V gap = sub(V{s.v1[0] + t.v2[0], s.v1[1] + t.v2[1], s.v1[2] + t.v2[2]},
                    V{s.v0[0] + s.v2[0], s.v0[1] + s.v2[1], s.v0[2] + s.v2[2]});
  const double size = length(sub(s.v1, s.v0)) + length(sub(t.v2, s.v0));
  return length(gap) <= 1e-12 * size;
}

// A patch of scene_lanes.cl: the rows of the inverse of (e1, e2, N), N the
// unit normal (r0 and r1 orthogonal to N and to e2 or e1, scaled to give 1
// on the other edge), each with its offset at v0, then (the bound on
// u + v, the shape). A degenerate one's rows are zero.
void push_patch(std::vector<float>& out, const V& v0, const V& e1, const V& e2, int shape,
                bool parallelogram) {
  const V c = cross(e1, e2);
  const double area2 = length(c);
  std::array<V, 3> rows{};
  if (area2 > 0) {
    const V N = scaled(c, 1 / area2);
    const V a = cross(e2, N), b = cross(N, e1);
    rows = {scaled(a, 1 / dot(e1, a)), scaled(b, 1 / dot(e2, b)), N};
  }
  for (const V& r : rows) {
    for (double x : r) out.push_back(static_cast<float>(x));
    out.push_back(static_cast<float>(-dot(r, v0)));
  }
  out.insert(out.end(), {parallelogram ? 2.0f : 1.0f, as_float(shape), 0, 0});
}

double mean_of(const Vec3& v) { return (v[0] + v[1] + v[2]) / 3; }

}  // namespace

SceneData scene_data(const Render& r) {
  SceneData d;
  // Triangles in world space. A transform that mirrors (negative
  // determinant) turns the winding around, so the normal's sign undoes it.
  std::vector<Triangle> tris;
  std::vector<double> shape_area(r.shapes.size(), 0.0);
  std::vector<float> sign(r.shapes.size(), 1.0f);
  for (std::size_t k = 0; k < r.shapes.size(); ++k) {
    const Shape& s = r.shapes[k];
    const std::size_t before = tris.size();
    object_triangles(s, static_cast<int>(k), tris);
    for (std::size_t i = before; i < tris.size(); ++i) {
      Triangle& t = tris[i];
      t.v0 = s.transform.point(t.v0);
      t.v1 = s.transform.point(t.v1);
      t.v2 = s.transform.point(t.v2);
      shape_area[k] += 0.5 * length(cross(sub(t.v1, t.v0), sub(t.v2, t.v0)));
    }
    const bool mirrored = s.transform.determinant() < 0;
    sign[k] = (mirrored != s.flip_normals) ? -1.0f : 1.0f;
  }

  std::vector<Bounds> boxes(tris.size());
  for (std::size_t i = 0; i < tris.size(); ++i)
    for (int a = 0; a < 3; ++a) {
      boxes[i].lo[a] = static_cast<float>(std::min({tris[i].v0[a], tris[i].v1[a], tris[i].v2[a]}));
      boxes[i].hi[a] = static_cast<float>(std::max({tris[i].v0[a], tris[i].v1[a], tris[i].v2[a]}));
    }
  Bvh bvh = build_bvh(boxes);
  d.nodes = std::move(bvh.nodes);
  std::vector<std::uint32_t> position(tris.size());  // leaf order of each triangle
  for (std::size_t i = 0; i < bvh.order.size(); ++i) {
    const Triangle& t = tris[bvh.order[i]];
    position[bvh.order[i]] = static_cast<std::uint32_t>(i);
    const V e1 = sub(t.v1, t.v0), e2 = sub(t.v2, t.v0);
    for (const V& v : {t.v0, e1, e2}) {
      for (double x : v) d.tris.push_back(static_cast<float>(x));
      d.tris.push_back(0.0f);
    }
    d.tri_shape.push_back(t.shape);
    push_patch(d.planes, t.v0, e1, e2, t.shape, false);
  }
  // The patches of brute force: pairs of consecutive triangles of a shape
  // that make a parallelogram (a rectangle's, a quad's of a mesh) as one,
  // the rest alone; a cube's six faces after all of them, tested as its box.
  std::vector<float> faces;
  std::vector<std::size_t> boxed;  // the cubes whose faces these are
  for (std::size_t k = 0, i = 0; k < r.shapes.size(); ++k) {
    std::vector<float> own;
    for (; i < tris.size() && tris[i].shape == static_cast<int>(k); ++i) {
      const Triangle& t = tris[i];
      if (i + 1 < tris.size() && parallelogram(t, tris[i + 1])) {
        push_patch(own, t.v0, sub(t.v1, t.v0), sub(tris[i + 1].v2, t.v0), t.shape, true);
        ++i;
      } else {
        push_patch(own, t.v0, sub(t.v1, t.v0), sub(t.v2, t.v0), t.shape, false);
      }
    }
    const bool box = r.shapes[k].type == Shape::Type::Cube && own.size() == 6 * 16;
    std::vector<float>& out = box ? faces : d.patches;
    out.insert(out.end(), own.begin(), own.end());
    if (box) boxed.push_back(k);
  }
  d.nplain = d.npatches();
  d.patches.insert(d.patches.end(), faces.begin(), faces.end());
  std::uint32_t first_face = d.nplain;
  for (std::size_t k : boxed) {
    // World to object: the inverse of x -> A x + b, by the adjugate.
    const std::array<double, 12>& m = r.shapes[k].transform.m;
    auto a = [&](int i, int j) { return m[4 * i + j]; };
    const double det = r.shapes[k].transform.determinant();
    double inv[3][3];
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        const int i1 = (j + 1) % 3, i2 = (j + 2) % 3, j1 = (i + 1) % 3, j2 = (i + 2) % 3;
        inv[i][j] = (a(i1, j1) * a(i2, j2) - a(i1, j2) * a(i2, j1)) / det;
      }
    for (int i = 0; i < 3; ++i) {
      double w = 0;
      for (int j = 0; j < 3; ++j) {
        d.boxes.push_back(static_cast<float>(inv[i][j]));
        w -= inv[i][j] * m[4 * j + 3];
      }
      d.boxes.push_back(static_cast<float>(w));
    }
    d.boxes.insert(d.boxes.end(), {as_float(static_cast<std::int32_t>(first_face)), 0, 0, 0});
    first_face += 6;
  }

  // Spheres: the centre and radius in world space (the config allows only
  // similarities on spheres, so the radius scales by the cube root of the
  // determinant's magnitude).
  std::vector<int> sphere_of(r.shapes.size(), -1);
  for (std::size_t k = 0; k < r.shapes.size(); ++k) {
    const Shape& s = r.shapes[k];
    if (s.type != Shape::Type::Sphere) continue;
    const V c = s.transform.point(s.center);
    const double radius = s.radius * std::cbrt(std::abs(s.transform.determinant()));
    sphere_of[k] = static_cast<int>(d.spheres.size() / 8);
    shape_area[k] = 4 * std::numbers::pi * radius * radius;
    for (double x : c) d.spheres.push_back(static_cast<float>(x));
    d.spheres.push_back(static_cast<float>(radius));
    d.spheres.insert(d.spheres.end(), {as_float(static_cast<std::int32_t>(k)), 0, 0, 0});
  }

  // Lights by power: pi times area times the mean of the emitted radiance.
  std::vector<double> power(r.shapes.size(), 0.0);
  for (std::size_t k = 0; k < r.shapes.size(); ++k)
    if (r.shapes[k].emits()) power[k] = std::numbers::pi * shape_area[k] * mean_of(r.shapes[k].emission);
  for (double p : power) d.light_power += p;

  for (std::size_t k = 0; k < r.shapes.size(); ++k) {
    const Shape& s = r.shapes[k];
    const double pick = d.light_power > 0 ? power[k] / d.light_power : 0.0;
    const double pdf = s.type == Shape::Type::Sphere ? pick
                       : shape_area[k] > 0          ? pick / shape_area[k]
                                                    : 0.0;
    for (double x : s.emission) d.shapes.push_back(static_cast<float>(x));
    d.shapes.push_back(as_float(s.material));
    d.shapes.insert(d.shapes.end(), {static_cast<float>(pdf), sign[k], 0, 0});
  }
  for (const Material& m : r.materials) {
    for (double x : m.reflectance) d.materials.push_back(static_cast<float>(x));
    d.materials.push_back(static_cast<float>(m.ior));
    d.materials.insert(d.materials.end(), {as_float(static_cast<std::int32_t>(m.type)),
                                           as_float(m.two_sided ? 1 : 0), 0, 0});
  }

  // The lights' distribution: each emitting triangle by its share of its
  // shape's power (its area's share), each emitting sphere by its own.
  std::vector<double> weights;
  for (std::size_t i = 0; i < tris.size(); ++i) {
    const int k = tris[i].shape;
    if (power[k] <= 0) continue;
    const Triangle& t = tris[i];
    const double area = 0.5 * length(cross(sub(t.v1, t.v0), sub(t.v2, t.v0)));
    if (area <= 0) continue;
    weights.push_back(power[k] * area / shape_area[k]);
    d.light_prim.push_back(static_cast<std::int32_t>(position[i]));
  }
  for (std::size_t k = 0; k < r.shapes.size(); ++k)
    if (sphere_of[k] >= 0 && power[k] > 0) {
      weights.push_back(power[k]);
      d.light_prim.push_back(-1 - sphere_of[k]);
    }
  double total = 0;
  for (double w : weights) total += w;
  double run = 0;
  for (std::size_t i = 0; i < weights.size(); ++i) {
    run += weights[i];
    d.light_cdf.push_back(i + 1 == weights.size() ? 1.0f : static_cast<float>(run / total));
  }
  return d;
}

std::vector<float> camera_data(const Render& r) {
  const Camera& c = r.camera;
  const V forward = normalized(sub(c.target, c.origin));
  const V right = normalized(cross(forward, c.up));
  const V up = cross(right, forward);
  // fov spans the smaller axis; the other gets the aspect ratio on top.
  const double t = std::tan(c.fov * std::numbers::pi / 360);
  const double w = r.width, h = r.height;
  const double sx = w >= h ? t * w / h : t, sy = w >= h ? t : t * h / w;
  std::vector<float> out;
  auto push = [&](const V& v, double s) {
    for (double x : v) out.push_back(static_cast<float>(x * s));
    out.push_back(0.0f);
  };
  push(c.origin, 1);
  push(forward, 1);
  push(right, sx);
  push(up, sy);
  return out;
}

}  // namespace strata
