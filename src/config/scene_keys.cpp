// A render's scene: [camera] and [background] here, then the materials and
// the shapes (material_keys.cpp, shape_keys.cpp).
#include <cmath>

#include "config/scene_input.hpp"

namespace strata::cfg {
namespace {

const std::vector<std::string> kCameraKeys = {"origin", "target", "up", "fov"};

Vec3 minus(const Vec3& a, const Vec3& b) { return {a[0] - b[0], a[1] - b[1], a[2] - b[2]}; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
}
double length(const Vec3& a) { return std::sqrt(a[0] * a[0] + a[1] * a[1] + a[2] * a[2]); }

// origin and target are required; up and fov have Camera's defaults.
void read_camera(const SceneInput& in, Render& r) {
  Ctx& c = in.c;
  const std::string key = in.key("camera");
  const toml::node* n = in.t.get("camera");
  if (!n) {
    c.error(in.line, key,
            "is missing; a render needs a camera, e.g. [" + in.table("camera") +
                "] with origin = [0, 0, 4] and target = [0, 0, 0]");
    return;
  }
  const toml::table* t = table_at(c, *n, key, "{ origin = [0, 0, 4], target = [0, 0, 0] }");
  if (!t) return;
  unknown_keys(c, *t, kCameraKeys, key);
  Camera& cam = r.camera;
  bool ok = true;
  for (const char* k : {"origin", "target"}) {
    const toml::node* p = t->get(k);
    if (!p) {
      c.error(line_of(*n), key + "." + k,
              std::string("is missing; give the camera's ") +
                  (k[0] == 'o' ? "position" : "point it looks at") + " as [x, y, z]");
      ok = false;
    } else if (auto v = read_vec3(c, *p, key + "." + k)) {
      (k[0] == 'o' ? cam.origin : cam.target) = *v;
    } else {
      ok = false;
    }
  }
  const toml::node* up = t->get("up");
  if (up) {
    if (auto v = read_vec3(c, *up, key + ".up"))
      cam.up = *v;
    else
      ok = false;
  }
  if (const toml::node* f = t->get("fov")) {
    auto v = read_finite(c, *f, key + ".fov");
    if (v && !(*v > 0 && *v < 180))
      c.error(line_of(*f), key + ".fov",
              "must be between 0 and 180 degrees (the view along the image's smaller axis)");
    else if (v)
      cam.fov = *v;
  }
  if (!ok) return;
  const Vec3 d = minus(cam.target, cam.origin);
  if (length(d) == 0) {
    c.error(line_of(*t->get("target")), key + ".target",
            "is the camera's origin; the camera needs a point to look at away from itself");
    return;
  }
  // Parallel when the sine of their angle is at most 1e-9.
  if (length(cross(d, cam.up)) <= 1e-9 * length(d) * length(cam.up))
    c.error(up ? line_of(*up) : line_of(*n), key + ".up",
            std::string(up ? "is" : "defaults to [0, 1, 0], which is") +
                " parallel to the view direction (target - origin) or zero, so the image has "
                "no vertical; give an up that is not along the view");
}

void read_background(const SceneInput& in, Render& r) {
  const std::string key = in.key("background");
  const toml::node* n = in.t.get("background");
  if (!n) return;
  const toml::table* t = table_at(in.c, *n, key, "{ radiance = [0.1, 0.1, 0.1] }");
  if (!t) return;
  unknown_keys(in.c, *t, {"radiance"}, key);
  if (const toml::node* rad = t->get("radiance"))
    if (auto v = read_color(in.c, *rad, key + ".radiance", false)) r.background = *v;
}

}  // namespace

const std::vector<std::string>& scene_table_names() {
  static const std::vector<std::string> names = {"camera", "background", "materials", "shapes"};
  return names;
}

void read_scene(const SceneInput& in, Render& r) {
  read_camera(in, r);
  read_background(in, r);
  read_materials(in, r);
  read_shapes(in, r);
}

}  // namespace strata::cfg
