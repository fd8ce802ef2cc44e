// The scene as the render kernel sees it, and its ray queries for one ray:
// the nearest hit and occlusion through the BVH (render/bvh.cl) and the
// spheres, which render/scene_lanes.cl runs lane by lane in a big scene.
//
// Buffers (src/render/scene_data.hpp is the host side):
//  - tris: triangle i is tris[3i] = (v0, 0), tris[3i + 1] = (v1 - v0, 0),
//    tris[3i + 2] = (v2 - v0, 0), in world space, in the BVH's leaf order;
//    tri_shape[i] its shape.
//  - nodes: the BVH over tris (render/bvh.cl).
//  - spheres: sphere j is spheres[2j] = (center, radius), spheres[2j + 1] =
//    (as_float(shape), 0, 0, 0).
//  - shapes: shape k is shapes[2k] = (emission, as_float(material)),
//    shapes[2k + 1] = (light pdf, normal sign, 0, 0). The light pdf of a
//    triangle shape is its probability of being picked over its area (an
//    area density, the same at every point of it); of a sphere, its
//    probability of being picked.
//  - materials: material m is materials[2m] = (reflectance, ior),
//    materials[2m + 1] = (as_float(type), as_float(two_sided), 0, 0).
//  - lights: the cumulative probabilities light_cdf[0 .. n) of the emitters
//    light_prim[0 .. n): a triangle index, or -1 - j for sphere j.
//  - planes, boxes: the patches and boxes of render/scene_lanes.cl.

typedef struct {
  __global const float4* tris;
  __global const int* tri_shape;
  uint ntris;
  __global const float4* nodes;
  __global const float4* spheres;
  uint nspheres;
  __global const float4* shapes;
  __global const float4* materials;
  __global const float* light_cdf;
  __global const int* light_prim;
  uint nlights;
  __global const float4* planes;
  uint npatches;
  __global const float4* boxes;
  uint nboxes;
} Scene;

typedef struct {
  float t;
  int prim;  // triangle index, or -1 - j for sphere j; -2^31 for none
  float b1, b2;
} Hit;

#define STRATA_NO_HIT (-2147483647 - 1)

// The nearer root of |o + t d - c| = r with t in (0, *t), by the
// quadratic's stable form (d need not be normalized).
STRATA_INLINE bool strata_sphere_hit(float4 s, float3 o, float3 d, float* t) {
  const float3 oc = o - s.xyz;
  const float a = dot(d, d), b = dot(oc, d);
  // c through the squared distance from the centre to the ray's line, which
  // does not cancel the way |oc|^2 - r^2 does far from the sphere.
  const float3 perp = oc - (b / a) * d;
  const float disc = a * (s.w * s.w - dot(perp, perp));
  if (disc < 0) return false;
  const float q = -(b + copysign(sqrt(disc), b));
  const float c = dot(oc, oc) - s.w * s.w;
  float t0 = c / q, t1 = q / a;
  if (t0 > t1) {
    const float x = t0;
    t0 = t1;
    t1 = x;
  }
  if (t0 > 0 && t0 < *t) {
    *t = t0;
    return true;
  }
  if (t1 > 0 && t1 < *t) {
    *t = t1;
    return true;
  }
  return false;
}

STRATA_INLINE Hit strata_nearest(const Scene* sc, float3 o, float3 d, float tmax) {
  Hit h;
  h.t = tmax;
  h.prim = STRATA_NO_HIT;
  h.b1 = h.b2 = 0;
  const int tri = bvh_nearest(sc->nodes, sc->tris, o, d, &h.t, &h.b1, &h.b2);
  if (tri >= 0) h.prim = tri;
  for (uint j = 0; j < sc->nspheres; ++j)
    if (strata_sphere_hit(sc->spheres[2 * j], o, d, &h.t)) h.prim = -1 - (int)j;
  return h;
}

STRATA_INLINE bool strata_occluded(const Scene* sc, float3 o, float3 d, float tmax) {
  for (uint j = 0; j < sc->nspheres; ++j) {
    float t = tmax;
    if (strata_sphere_hit(sc->spheres[2 * j], o, d, &t)) return true;
  }
  return bvh_occluded(sc->nodes, sc->tris, o, d, tmax);
}
