// [materials.NAME]: type = "diffuse" (reflectance), "mirror" (reflectance)
// or "dielectric" (ior), and two_sided for the first two.
#include <algorithm>
#include <cmath>

#include "config/render_names.hpp"
#include "config/scene_input.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kMaterialKeys = {"type", "reflectance", "ior", "two_sided"};

// A material with problems is kept all the same (the job is refused
// anyway), so that the shapes naming it are not refused for that too.
std::optional<Material> read_material(Ctx& c, const std::string& name, const toml::node& n,
                                      const std::string& key) {
  const toml::table* t =
      table_at(c, n, key, "{ type = \"diffuse\", reflectance = [0.8, 0.8, 0.8] }");
  if (!t) return std::nullopt;
  unknown_keys(c, *t, kMaterialKeys, key);
  Material m;
  m.name = name;
  m.line = line_of(n);
  const bool ok_before = c.ok;
  c.ok = true;
  const toml::node* type = t->get("type");
  if (!type) {
    c.error(line_of(n), key + ".type",
            "is missing; say which material: " + quoted_list(material_type_names()));
  } else if (!type->as_string()) {
    c.error(line_of(*type), key + ".type", "must be a string, got " + type_name(*type));
  } else if (auto mt = material_type_from_string(type->as_string()->get())) {
    m.type = *mt;
  } else {
    const std::string s = type->as_string()->get();
    const std::string hint = closest_key(s, material_type_names());
    c.error(line_of(*type), key + ".type",
            "unknown material type '" + s + "'; expected " + quoted_list(material_type_names()) +
                (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
  }
  // The keys that do not fit the type are reported only once it is known.
  const bool typed = c.ok;
  const bool dielectric = m.type == Material::Type::Dielectric;
  m.reflectance = m.type == Material::Type::Mirror ? Vec3{1, 1, 1} : Vec3{0.5, 0.5, 0.5};
  if (const toml::node* v = t->get("reflectance")) {
    if (typed && dielectric)
      c.error(line_of(*v), key + ".reflectance",
              "has no meaning for a dielectric (its reflection and transmission follow from "
              "ior by Fresnel's equations); leave it out");
    else if (auto rho = read_color(c, *v, key + ".reflectance", true))
      m.reflectance = *rho;
  }
  if (const toml::node* v = t->get("ior")) {
    if (typed && !dielectric) {
      c.error(line_of(*v), key + ".ior",
              std::string("has no meaning for a ") + to_string(m.type) +
                  " material; only a dielectric has an index of refraction");
    } else if (auto ior = read_finite(c, *v, key + ".ior")) {
      if (*ior > 0)
        m.ior = *ior;
      else
        c.error(line_of(*v), key + ".ior",
                "must be above 0 (the index of refraction inside over outside, 1.5 for "
                "glass)");
    }
  }
  if (const toml::node* v = t->get("two_sided")) {
    if (typed && dielectric)
      c.error(line_of(*v), key + ".two_sided",
              "has no meaning for a dielectric, which has no back side (a ray from inside "
              "refracts out); leave it out");
    else if (auto b = read_bool(c, *v, key + ".two_sided"))
      m.two_sided = *b;
  }
  c.ok = ok_before && c.ok;
  return m;
}

}  // namespace

void read_materials(const SceneInput& in, Render& r) {
  const std::string key = in.key("materials");
  const toml::node* n = in.t.get("materials");
  if (!n) return;
  const toml::table* t =
      table_at(in.c, *n, key, "[materials.white] with type = \"diffuse\" (one table per material)");
  if (!t) return;
  for (auto&& [k, v] : *t) {
    const std::string name(k.str());
    if (auto m = read_material(in.c, name, v, key + "." + name)) r.materials.push_back(*m);
  }
  std::sort(r.materials.begin(), r.materials.end(),
            [](const Material& a, const Material& b) { return a.name < b.name; });
}

}  // namespace strata::cfg
