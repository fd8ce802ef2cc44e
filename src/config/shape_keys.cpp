// [[shapes]]: type = "rectangle", "cube", "sphere" (center, radius) or
// "mesh" (file), with a material, an emission, a transform and
// flip_normals. A mesh is read here, so that a bad OBJ is a config problem
// with its line, found before anything runs.
#include <cmath>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>

#include "config/render_names.hpp"
#include "config/scene_input.hpp"
#include "core/hash.hpp"
#include "core/text.hpp"
#include "scene/mesh.hpp"

namespace strata::cfg {
namespace {

namespace fs = std::filesystem;

const std::vector<std::string> kShapeKeys = {"type",         "material", "emission", "transform",
                                             "flip_normals", "center",   "radius",   "file"};

// Shapes that use one OBJ share its mesh, read once.
struct LoadedMesh {
  std::shared_ptr<const Mesh> mesh;
  std::string hash;
};
using MeshCache = std::map<std::string, LoadedMesh>;

std::string file_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A sphere stays a sphere under a similarity: A^T A = s^2 I.
bool is_similarity(const Transform& t) {
  double g[3][3];
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      g[i][j] = t.m[i] * t.m[j] + t.m[4 + i] * t.m[4 + j] + t.m[8 + i] * t.m[8 + j];
  const double s2 = (g[0][0] + g[1][1] + g[2][2]) / 3;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (std::abs(g[i][j] - (i == j ? s2 : 0.0)) > 1e-9 * s2) return false;
  return true;
}

void read_type(Ctx& c, const toml::table& t, const std::string& key, int line, Shape& s) {
  const toml::node* n = t.get("type");
  if (!n) {
    c.error(line, key + ".type", "is missing; say which shape: " + quoted_list(shape_type_names()));
    return;
  }
  if (!n->as_string()) {
    c.error(line_of(*n), key + ".type", "must be a string, got " + type_name(*n));
    return;
  }
  const std::string name = n->as_string()->get();
  if (auto st = shape_type_from_string(name)) {
    s.type = *st;
    return;
  }
  const std::string hint = closest_key(name, shape_type_names());
  c.error(line_of(*n), key + ".type",
          "unknown shape type '" + printable(name) + "'; expected " +
              quoted_list(shape_type_names()) +
              (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
}

void read_material_name(Ctx& c, const toml::table& t, const std::string& key, int line,
                        const Render& r, Shape& s) {
  const toml::node* n = t.get("material");
  std::vector<std::string> names;
  for (const Material& m : r.materials) names.push_back(m.name);
  const std::string defined = names.empty()
                                  ? "no materials are defined; add a [materials.NAME] table"
                                  : "the materials are " + quoted_list(names);
  if (!n) {
    c.error(line, key + ".material", "is missing; name the shape's material (" + defined + ")");
    return;
  }
  if (!n->as_string()) {
    c.error(line_of(*n), key + ".material", "must be a string, got " + type_name(*n));
    return;
  }
  const std::string name = n->as_string()->get();
  for (std::size_t i = 0; i < r.materials.size(); ++i)
    if (r.materials[i].name == name) {
      s.material = static_cast<int>(i);
      return;
    }
  const std::string hint = closest_key(name, names);
  c.error(line_of(*n), key + ".material",
          "names the material '" + printable(name) + "', which is not defined; " + defined +
              (hint.empty() ? "" : " (did you mean '" + hint + "'?)"));
}

// file = "x.obj", from the folder of the file that names it.
void read_mesh(const SceneInput& in, const toml::node& n, const std::string& key, Shape& s,
               MeshCache& cache) {
  Ctx& c = in.c;
  if (!n.as_string()) {
    c.error(line_of(n), key, "must be a string (the path of an OBJ file), got " + type_name(n));
    return;
  }
  fs::path p = n.as_string()->get();
  if (p.is_relative()) p = in.folder / p;
  s.file = p.lexically_normal().string();
  auto it = cache.find(s.file);
  if (it == cache.end()) {
    try {
      auto mesh = std::make_shared<const Mesh>(read_obj(s.file));
      it = cache.emplace(s.file, LoadedMesh{mesh, hex64(fnv1a64(file_bytes(s.file)))}).first;
    } catch (const MeshError& e) {
      c.error(line_of(n), key,
              "cannot use the mesh " + s.file + (e.line ? ":" + std::to_string(e.line) : "") +
                  ": " + e.what());
      return;
    }
  }
  s.mesh = it->second.mesh;
  s.file_hash = it->second.hash;
}

// The keys that only one type takes.
void read_type_keys(const SceneInput& in, const toml::table& t, const std::string& key, int line,
                    bool typed, Shape& s, MeshCache& cache) {
  Ctx& c = in.c;
  for (const char* k : {"center", "radius", "file"}) {
    const toml::node* n = t.get(k);
    const Shape::Type owner = k[0] == 'f' ? Shape::Type::Mesh : Shape::Type::Sphere;
    if (!n || !typed || s.type == owner) continue;
    c.error(line_of(*n), key + "." + k,
            std::string("has no meaning for a ") + to_string(s.type) + "; only a " +
                to_string(owner) + " takes " + k);
  }
  if (!typed) return;
  if (s.type == Shape::Type::Sphere) {
    if (const toml::node* n = t.get("center"))
      if (auto v = read_vec3(c, *n, key + ".center")) s.center = *v;
    if (const toml::node* n = t.get("radius")) {
      auto v = read_finite(c, *n, key + ".radius");
      if (v && *v > 0)
        s.radius = *v;
      else if (v)
        c.error(line_of(*n), key + ".radius", "must be above 0");
    }
  }
  if (s.type == Shape::Type::Mesh) {
    if (const toml::node* n = t.get("file"))
      read_mesh(in, *n, key + ".file", s, cache);
    else
      c.error(line, key + ".file", "is missing; a mesh is read from an OBJ file: file = \"x.obj\"");
  }
}

void read_shape(const SceneInput& in, const toml::table& t, const std::string& key, Render& r,
                MeshCache& cache) {
  Ctx& c = in.c;
  unknown_keys(c, t, kShapeKeys, key);
  Shape s;
  s.line = line_of(t);
  const bool ok_before = c.ok;
  c.ok = true;
  read_type(c, t, key, s.line, s);
  const bool typed = c.ok;
  read_material_name(c, t, key, s.line, r, s);
  if (const toml::node* n = t.get("emission"))
    if (auto v = read_color(c, *n, key + ".emission", false)) s.emission = *v;
  const toml::node* tn = t.get("transform");
  if (tn)
    if (auto m = read_transform(c, *tn, key + ".transform")) {
      s.transform = *m;
      if (typed && s.type == Shape::Type::Sphere && !is_similarity(s.transform))
        c.error(line_of(*tn), key + ".transform",
                "must keep a sphere round: a sphere takes translate, rotate and a uniform scale "
                "(one number, or three equal ones) only; for a stretched one use a mesh");
    }
  if (const toml::node* n = t.get("flip_normals"))
    if (auto b = read_bool(c, *n, key + ".flip_normals")) s.flip_normals = *b;
  read_type_keys(in, t, key, s.line, typed, s, cache);
  c.ok = ok_before && c.ok;
  r.shapes.push_back(std::move(s));
}

}  // namespace

void read_shapes(const SceneInput& in, Render& r) {
  const std::string key = in.key("shapes");
  const toml::node* n = in.t.get("shapes");
  if (!n) {
    in.c.error(in.line, key,
               "is missing; a scene needs shapes: add [[" + in.table("shapes") +
                   "]] tables, e.g. with type = \"sphere\" and material = \"white\"");
    return;
  }
  const toml::array* a = n->as_array();
  if (a && a->empty()) {
    in.c.error(line_of(*n), key, "is empty; a scene needs at least one shape");
    return;
  }
  if (!a || !a->is_array_of_tables()) {
    in.c.error(line_of(*n), key,
               "must be an array of tables: write each shape under [[" + in.table("shapes") + "]]");
    return;
  }
  MeshCache cache;
  for (std::size_t i = 0; i < a->size(); ++i)
    read_shape(in, *a->get(i)->as_table(), key + "[" + std::to_string(i) + "]", r, cache);
}

}  // namespace strata::cfg
