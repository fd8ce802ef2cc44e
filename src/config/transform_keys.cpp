// transform = [ { translate = [x, y, z] }, { rotate = { axis = [x, y, z],
// angle = degrees } }, { scale = [x, y, z] } ]: steps composed in the order
// written, so that [A, B, C] is the map A B C and a point goes through C
// first (the order of Mitsuba's and pbrt's transform lists).
#include <algorithm>
#include <cmath>
#include <numbers>

#include "config/scene_input.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kSteps = {"translate", "rotate", "scale"};
const char* kExample =
    "[ { translate = [0, 1, 0] }, { rotate = { axis = [0, 1, 0], angle = 90 } }, "
    "{ scale = 0.5 } ]";

double norm(const Vec3& v) { return std::sqrt(v[0] * v[0] + v[1] * v[1] + v[2] * v[2]); }

Transform translation(const Vec3& t) {
  Transform m;
  m.m[3] = t[0];
  m.m[7] = t[1];
  m.m[11] = t[2];
  return m;
}

Transform scaling(const Vec3& s) {
  Transform m;
  m.m[0] = s[0];
  m.m[5] = s[1];
  m.m[10] = s[2];
  return m;
}

// Right-handed, about the unit axis (Rodrigues' formula). Multiples of 90
// degrees get exact sines and cosines, so that a wall turned by 90 degrees
// is exactly axis-aligned rather than 6e-17 off.
Transform rotation(const Vec3& axis, double degrees) {
  const double l = norm(axis);
  const double x = axis[0] / l, y = axis[1] / l, z = axis[2] / l;
  double s = std::sin(degrees * std::numbers::pi / 180);
  double c = std::cos(degrees * std::numbers::pi / 180);
  if (std::fmod(degrees, 90.0) == 0) {
    static constexpr double kSin[] = {0, 1, 0, -1};
    const auto quarter = static_cast<long long>(std::fmod(degrees / 90, 4.0) + 4) % 4;
    s = kSin[quarter];
    c = kSin[(quarter + 1) % 4];
  }
  const double t = 1 - c;
  Transform m;
  m.m = {t * x * x + c,     t * x * y - s * z, t * x * z + s * y, 0,
         t * x * y + s * z, t * y * y + c,     t * y * z - s * x, 0,
         t * x * z - s * y, t * y * z + s * x, t * z * z + c,     0};
  return m;
}

std::optional<Transform> read_rotate(Ctx& c, const toml::node& n, const std::string& key) {
  const toml::table* t = table_at(c, n, key, "{ axis = [0, 1, 0], angle = 90 }");
  if (!t) return std::nullopt;
  unknown_keys(c, *t, {"axis", "angle"}, key);
  const toml::node* axis = t->get("axis");
  const toml::node* angle = t->get("angle");
  if (!axis || !angle) {
    c.error(line_of(n), key + (axis ? ".angle" : ".axis"),
            axis ? "is missing; give the angle in degrees (right-handed about the axis)"
                 : "is missing; give the axis to turn about as [x, y, z]");
    return std::nullopt;
  }
  auto a = read_vec3(c, *axis, key + ".axis");
  auto d = read_finite(c, *angle, key + ".angle");
  if (!a || !d) return std::nullopt;
  if (norm(*a) == 0 || !std::isfinite(norm(*a))) {
    c.error(line_of(*axis), key + ".axis",
            "is zero; a rotation needs an axis to turn about (e.g. [0, 1, 0] for y)");
    return std::nullopt;
  }
  return rotation(*a, *d);
}

std::optional<Transform> read_scale(Ctx& c, const toml::node& n, const std::string& key) {
  Vec3 s;
  if (as_number(n)) {
    auto x = read_finite(c, n, key);
    if (!x) return std::nullopt;
    s = {*x, *x, *x};
  } else if (auto v3 = read_vec3(c, n, key)) {
    s = *v3;
  } else {
    return std::nullopt;
  }
  // Zero, or so small beside the largest that the shape is flat in floats.
  const double most = std::max({std::abs(s[0]), std::abs(s[1]), std::abs(s[2])});
  if (!(std::min({std::abs(s[0]), std::abs(s[1]), std::abs(s[2])}) > 1e-9 * most)) {
    c.error(line_of(n), key,
            "has a zero component, which flattens the shape to nothing; every axis needs a "
            "scale other than 0 (a negative one mirrors)");
    return std::nullopt;
  }
  return scaling(s);
}

std::optional<Transform> read_step(Ctx& c, const toml::node& n, const std::string& key) {
  const toml::table* t = n.as_table();
  if (!t || t->size() != 1) {
    c.error(line_of(n), key,
            "each step of a transform is a table of one key, translate, rotate or scale, e.g. " +
                std::string(kExample));
    return std::nullopt;
  }
  const auto step = t->cbegin();
  const std::string name(step->first.str());
  const toml::node& v = step->second;
  const std::string sub = key + "." + name;
  if (name == "translate") {
    if (auto tr = read_vec3(c, v, sub)) return translation(*tr);
    return std::nullopt;
  }
  if (name == "rotate") return read_rotate(c, v, sub);
  if (name == "scale") return read_scale(c, v, sub);
  const std::string hint = closest_key(name, kSteps);
  c.error(static_cast<int>(step->first.source().begin.line), sub,
          "unknown transform step; expected translate, rotate or scale" +
              (hint.empty() ? std::string("") : " (did you mean '" + hint + "'?)"));
  return std::nullopt;
}

}  // namespace

std::optional<Transform> read_transform(Ctx& c, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a) {
    c.error(line_of(n), key, "must be a list of steps, e.g. " + std::string(kExample));
    return std::nullopt;
  }
  Transform m;
  bool ok = true;
  for (std::size_t i = 0; i < a->size(); ++i) {
    if (auto step = read_step(c, *a->get(i), key + "[" + std::to_string(i) + "]"))
      m = m * *step;
    else
      ok = false;
  }
  if (!ok) return std::nullopt;
  // Degenerate when the volume of the columns' box is ~0 beside the
  // product of their lengths: flat, whatever the shape's size.
  double lengths = 1;
  for (int j = 0; j < 3; ++j) lengths *= norm({m.m[j], m.m[4 + j], m.m[8 + j]});
  const double det = m.determinant();
  if (!std::isfinite(det) || !std::isfinite(m.m[3] + m.m[7] + m.m[11]) ||
      !(std::abs(det) > 1e-9 * lengths)) {
    c.error(line_of(n), key,
            "is degenerate (its determinant is about 0, or it overflows): the steps flatten the "
            "shape; check the scales");
    return std::nullopt;
  }
  return m;
}

}  // namespace strata::cfg
