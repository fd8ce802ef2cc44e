#pragma once
// A render job's scene as the kernel reads it (kernels/render/scene.cl has
// the layout): every surface but spheres as world-space triangles in BVH
// leaf order, spheres apart, per-shape emission and light densities,
// materials, and the lights' cumulative distribution by power.
#include <cstdint>
#include <vector>

#include "scene/bvh.hpp"
#include "strata/job.hpp"

namespace strata {

struct SceneData {
  std::vector<float> tris;      // 12 per triangle: v0, e1, e2 as float4s
  std::vector<std::int32_t> tri_shape;
  // scene_lanes.cl's patches, 16 floats each: one per triangle in leaf
  // order (planes), or for brute force (patches) the nplain parallelograms
  // of two triangles and lone triangles, then the six faces of each cube,
  // whose boxes (16 floats each) are tested in their place.
  std::vector<float> planes, patches, boxes;
  std::uint32_t nplain = 0;
  std::uint32_t npatches() const { return static_cast<std::uint32_t>(patches.size() / 16); }
  std::uint32_t nboxes() const { return static_cast<std::uint32_t>(boxes.size() / 16); }
  std::vector<BvhNode> nodes;
  std::vector<float> spheres;   // 8 per sphere
  std::vector<float> shapes;    // 8 per shape
  std::vector<float> materials; // 8 per material
  std::vector<float> light_cdf;
  std::vector<std::int32_t> light_prim;
  std::uint32_t ntris() const { return static_cast<std::uint32_t>(tri_shape.size()); }
  std::uint32_t nspheres() const { return static_cast<std::uint32_t>(spheres.size() / 8); }
  std::uint32_t nlights() const { return static_cast<std::uint32_t>(light_prim.size()); }
  // The emitted power of each emitter, summed (zero: no lights to sample).
  double light_power = 0;
};

SceneData scene_data(const Render& render);

// The camera as the kernel's four float4s: origin, forward, and the image's
// +x and +y scaled to the film at unit distance.
std::vector<float> camera_data(const Render& render);

}  // namespace strata
