#pragma once
// What a job of type "render" renders: an image of a scene by path tracing,
// one integral per pixel (docs/RENDER.md). Everything here is resolved:
// transforms composed into one matrix per shape, materials named by index,
// meshes read from their files.
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace strata {

using Vec3 = std::array<double, 3>;

// An affine map x -> A x + b, kept as the 3x4 row-major matrix [A | b].
struct Transform {
  std::array<double, 12> m{1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0};
  Vec3 point(const Vec3& p) const;
  Vec3 vector(const Vec3& v) const;
  // The map that applies `o` first, then this one.
  Transform operator*(const Transform& o) const;
  double determinant() const;  // of A
};

// The values are the render kernel's numbers (kernels/common/shared.h).
struct Material {
  enum class Type { Diffuse = 0, Mirror = 1, Dielectric = 2 };
  std::string name;
  Type type = Type::Diffuse;
  Vec3 reflectance{0.5, 0.5, 0.5};  // diffuse, mirror: in [0, 1] per channel
  double ior = 1.5;                 // dielectric: inside over outside, > 0
  // Diffuse and mirror surfaces reflect on their front side only (the side
  // the normal points to) unless two-sided; a dielectric has no back side.
  bool two_sided = false;
  int line = 0;  // where the config defines it
};

// A triangle mesh read from an OBJ file (src/scene/mesh.hpp).
struct Mesh;

struct Shape {
  // rectangle: [-1,1]^2 at z = 0, normal +z; cube: [-1,1]^3, normals out;
  // sphere: center, radius; mesh: the OBJ's triangles. All in object space,
  // placed in the world by `transform`.
  enum class Type { Rectangle = 0, Cube = 1, Sphere = 2, Mesh = 3 };
  Type type = Type::Rectangle;
  int material = 0;  // index into Render::materials
  // Radiance emitted on the front side (an area light); zero for none.
  Vec3 emission{0, 0, 0};
  Transform transform;  // object to world, the config's list composed
  bool flip_normals = false;
  Vec3 center{0, 0, 0};  // sphere, object space
  double radius = 1;
  std::string file;       // mesh: the OBJ's path, relative paths taken from the config's folder
  std::string file_hash;  // mesh: a hash of the OBJ's bytes, so that resolved() sees edits
  std::shared_ptr<const Mesh> mesh;
  int line = 0;  // where the config defines it
  bool emits() const { return emission[0] > 0 || emission[1] > 0 || emission[2] > 0; }
};

// A pinhole camera at `origin` looking at `target`; image +x is
// forward x up, image +y is up.
struct Camera {
  Vec3 origin{0, 0, 1};
  Vec3 target{0, 0, 0};
  Vec3 up{0, 1, 0};
  double fov = 39.3077;  // degrees, along the image's smaller axis
};

struct Render {
  int width = 256, height = 256;
  // As Mitsuba defines it: the most path segments (1: emitters seen
  // directly; 2: direct light only); -1 unbounded.
  int max_depth = 8;
  int rr_depth = 5;  // Russian roulette at this depth and beyond
  bool nee = true;   // next-event estimation with MIS; false: BSDF sampling alone
  Camera camera;
  Vec3 background{0, 0, 0};  // radiance of rays that escape
  std::vector<Material> materials;
  std::vector<Shape> shapes;
  std::string scene_file;           // where the scene was read from; "" when inline
  std::string reference;            // an EXR the image is compared with; "" for none
  std::optional<double> exposure;   // stops, for the PNG preview
  std::uint64_t min_spp = 16;       // adaptive: samples before a pixel may stop
  std::uint64_t pixels() const {
    return static_cast<std::uint64_t>(width) * static_cast<std::uint64_t>(height);
  }
};

}  // namespace strata
