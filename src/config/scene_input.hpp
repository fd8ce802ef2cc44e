#pragma once
// The reader of a render's scene: its camera, background, materials and
// shapes, from the [[job]] table itself or from the top level of a scene
// file (scene = "x.toml"). The same readers serve both; only where problems
// are reported (the config or the scene file, "job[0].camera" or "camera")
// and where relative paths start differ.
#include <toml++/toml.h>

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "config/toml_util.hpp"
#include "strata/config.hpp"
#include "strata/render.hpp"

namespace strata::cfg {

struct SceneInput {
  Ctx& c;                        // the config's problems, or the scene file's
  const toml::table& t;          // the [[job]] table, or the scene file's root
  std::string prefix;            // "job[0]." before each key, or "" in a scene file
  std::filesystem::path folder;  // where a mesh's relative path starts
  int line = 0;                  // for a table that is missing: the [[job]] header, or 0
  std::string header;            // "job." before a table's name in examples, or ""
  std::string key(std::string_view k) const { return prefix + std::string(k); }
  std::string table(std::string_view k) const { return header + std::string(k); }
};

// The tables a scene is made of, which a scene file holds at its top level.
const std::vector<std::string>& scene_table_names();

// camera, background, materials, shapes (scene_keys.cpp).
void read_scene(const SceneInput& in, Render& r);
// [materials.NAME], sorted by name (material_keys.cpp).
void read_materials(const SceneInput& in, Render& r);
// [[shapes]], naming the materials already read (shape_keys.cpp).
void read_shapes(const SceneInput& in, Render& r);
// A shape's list of steps composed into one map; nullopt (reported) when
// the list is malformed or the map degenerate (transform_keys.cpp).
std::optional<Transform> read_transform(Ctx& c, const toml::node& n, const std::string& key);

// The values of a scene (scene_values.cpp). Each reports a wrong value at
// `key` (an array's item at key[i]) and returns nullopt.
std::optional<double> read_finite(Ctx& c, const toml::node& n, const std::string& key);
std::optional<bool> read_bool(Ctx& c, const toml::node& n, const std::string& key);
// Three finite numbers [x, y, z].
std::optional<Vec3> read_vec3(Ctx& c, const toml::node& n, const std::string& key);
// A colour: three numbers or one for all three, each at least 0 and, for a
// reflectance (`unit`), at most 1.
std::optional<Vec3> read_color(Ctx& c, const toml::node& n, const std::string& key, bool unit);
// The table at n, or nullptr after reporting that it is not one.
const toml::table* table_at(Ctx& c, const toml::node& n, const std::string& key,
                            const char* example);

}  // namespace strata::cfg
