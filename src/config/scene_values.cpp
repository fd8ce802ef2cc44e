// The values a scene is written in: numbers, flags, points and colours.
#include <cmath>
#include <sstream>

#include "config/scene_input.hpp"

namespace strata::cfg {
namespace {

std::string str(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

// One channel of a colour.
bool check_channel(Ctx& c, const toml::node& n, const std::string& key, bool unit, double& out) {
  auto v = as_number(n);
  if (!v || !std::isfinite(*v)) {
    c.error(line_of(n), key, "must be a finite number, got " + type_name(n));
    return false;
  }
  if (*v < 0) {
    c.error(line_of(n), key,
            "is negative (" + str(*v) + "); " +
                (unit ? "a reflectance is from 0 to 1" : "light has no negative radiance"));
    return false;
  }
  if (unit && *v > 1) {
    c.error(line_of(n), key,
            "is above 1 (" + str(*v) +
                "); a surface reflects at most the light it receives, so a reflectance is "
                "from 0 to 1");
    return false;
  }
  out = *v;
  return true;
}

}  // namespace

std::optional<double> read_finite(Ctx& c, const toml::node& n, const std::string& key) {
  auto v = as_number(n);
  if (v && std::isfinite(*v)) return v;
  c.error(line_of(n), key, "must be a finite number, got " + type_name(n));
  return std::nullopt;
}

std::optional<bool> read_bool(Ctx& c, const toml::node& n, const std::string& key) {
  if (auto b = n.as_boolean()) return b->get();
  c.error(line_of(n), key, "must be true or false, got " + type_name(n));
  return std::nullopt;
}

std::optional<Vec3> read_vec3(Ctx& c, const toml::node& n, const std::string& key) {
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) {
    c.error(line_of(n), key,
            "must be three numbers [x, y, z], got " +
                (a ? std::to_string(a->size()) + " values" : type_name(n)));
    return std::nullopt;
  }
  Vec3 v{};
  for (std::size_t i = 0; i < 3; ++i) {
    auto x = read_finite(c, *a->get(i), key + "[" + std::to_string(i) + "]");
    if (!x) return std::nullopt;
    v[i] = *x;
  }
  return v;
}

std::optional<Vec3> read_color(Ctx& c, const toml::node& n, const std::string& key, bool unit) {
  Vec3 v{};
  if (as_number(n)) {
    if (!check_channel(c, n, key, unit, v[0])) return std::nullopt;
    return Vec3{v[0], v[0], v[0]};
  }
  const toml::array* a = n.as_array();
  if (!a || a->size() != 3) {
    c.error(line_of(n), key,
            "must be three numbers [r, g, b] or one for all three, got " +
                (a ? std::to_string(a->size()) + " values" : type_name(n)));
    return std::nullopt;
  }
  for (std::size_t i = 0; i < 3; ++i)
    if (!check_channel(c, *a->get(i), key + "[" + std::to_string(i) + "]", unit, v[i]))
      return std::nullopt;
  return v;
}

const toml::table* table_at(Ctx& c, const toml::node& n, const std::string& key,
                            const char* example) {
  if (const toml::table* t = n.as_table()) return t;
  c.error(line_of(n), key,
          "must be a table, e.g. " + std::string(example) + "; got " + type_name(n));
  return nullptr;
}

}  // namespace strata::cfg
