// The scene as the render kernel sees it, and the geometric queries on it:
// nearest hit, occlusion, and sampling the area lights.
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

STRATA_INLINE int strata_hit_shape(const Scene* sc, int prim) {
  return prim >= 0 ? sc->tri_shape[prim] : as_int(sc->spheres[2 * (-1 - prim) + 1].x);
}

// The geometric normal at a hit, unit length, flipped where the shape says.
STRATA_INLINE float3 strata_hit_normal(const Scene* sc, int prim, float3 p, int shape) {
  const float sign = sc->shapes[2 * shape + 1].y;
  if (prim >= 0)
    return sign * normalize(cross(sc->tris[3 * prim + 1].xyz, sc->tris[3 * prim + 2].xyz));
  const float4 s = sc->spheres[2 * (-1 - prim)];
  return sign * normalize(p - s.xyz);
}

// The index of the first cdf entry above u: the light u picks.
STRATA_INLINE uint strata_pick_light(const Scene* sc, float u) {
  uint lo = 0, hi = sc->nlights - 1;
  while (lo < hi) {
    const uint mid = (lo + hi) / 2;
    if (sc->light_cdf[mid] > u)
      hi = mid;
    else
      lo = mid + 1;
  }
  return lo;
}

// Sphere j seen from p: the cosine of the half-angle of its cone and
// 1 - that cosine (computed without cancelling for small spheres); inside
// the sphere, cos = -1.
STRATA_INLINE float strata_cone_width(float4 s, float3 p, float* cos_max) {
  const float3 pc = s.xyz - p;
  const float d2 = dot(pc, pc), r2 = s.w * s.w;
  if (d2 <= r2 * 1.0001f) {
    *cos_max = -1;
    return 2;
  }
  const float sin2 = r2 / d2;
  *cos_max = sqrt(1 - sin2);
  return sin2 / (1 + *cos_max);
}

// The solid-angle density with which NEE samples direction towards point
// q on emitter `prim` (shape `shape`, normal n) from p.
STRATA_INLINE float strata_light_pdf(const Scene* sc, int prim, int shape, float3 p, float3 q,
                                     float3 n) {
  const float pick = sc->shapes[2 * shape + 1].x;
  const float3 pq = q - p;
  const float d2 = dot(pq, pq);
  const float cos_l = fabs(dot(n, pq)) * rsqrt(d2);
  if (prim >= 0) return pick * d2 / fmax(cos_l, 1e-12f);
  const float4 s = sc->spheres[2 * (-1 - prim)];
  float cos_max;
  const float width = strata_cone_width(s, p, &cos_max);
  if (cos_max < 0)  // inside: uniform by area
    return pick * d2 / (fmax(cos_l, 1e-12f) * 4 * M_PI_F * s.w * s.w);
  return pick / (2 * M_PI_F * width);
}

// An orthonormal frame around unit n (Duff et al., "Building an
// Orthonormal Basis, Revisited", JCGT 2017).
STRATA_INLINE void strata_frame(float3 n, float3* t, float3* b) {
  const float sign = copysign(1.0f, n.z);
  const float a = -1.0f / (sign + n.z);
  const float c = n.x * n.y * a;
  *t = (float3)(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  *b = (float3)(c, sign + n.y * n.y * a, -n.y);
}

typedef struct {
  float3 q, n;   // the point on the light, its normal
  float3 le;     // its emitted radiance towards p (zero from its back)
  float pdf;     // solid angle, the whole choice included
  int prim, shape;
} LightSample;

// Picks an emitter by power (u.z), then a point on it: uniform by area on
// triangles (u.xy), uniform in the cone of directions on a sphere seen
// from outside, by area from inside.
STRATA_INLINE LightSample strata_sample_light(const Scene* sc, float3 p, float4 u) {
  LightSample ls;
  const uint i = strata_pick_light(sc, u.z);
  ls.prim = sc->light_prim[i];
  ls.shape = strata_hit_shape(sc, ls.prim);
  if (ls.prim >= 0) {
    const float4 v0 = sc->tris[3 * ls.prim], e1 = sc->tris[3 * ls.prim + 1],
                 e2 = sc->tris[3 * ls.prim + 2];
    const float su = sqrt(u.x);
    ls.q = v0.xyz + (su * (1 - u.y)) * e1.xyz + (su * u.y) * e2.xyz;
  } else {
    const float4 s = sc->spheres[2 * (-1 - ls.prim)];
    float cos_max;
    const float width = strata_cone_width(s, p, &cos_max);
    if (cos_max < 0) {
      const float z = 1 - 2 * u.x, r = sqrt(fmax(0.0f, 1 - z * z)), phi = 2 * M_PI_F * u.y;
      ls.q = s.xyz + s.w * (float3)(r * cos(phi), r * sin(phi), z);
    } else {
      // A direction in the cone, then where it meets the sphere.
      const float one_minus_cos = u.x * width;
      const float cos_t = 1 - one_minus_cos;
      const float sin_t = sqrt(fmax(0.0f, one_minus_cos * (2 - one_minus_cos)));
      const float phi = 2 * M_PI_F * u.y;
      const float3 w = normalize(s.xyz - p);
      float3 t, b;
      strata_frame(w, &t, &b);
      const float3 dir = sin_t * cos(phi) * t + sin_t * sin(phi) * b + cos_t * w;
      float th = INFINITY;
      if (!strata_sphere_hit(s, p, dir, &th)) th = dot(s.xyz - p, dir);  // grazing: the tangent point
      ls.q = p + th * dir;
    }
  }
  ls.n = strata_hit_normal(sc, ls.prim, ls.q, ls.shape);
  const float3 toward = p - ls.q;
  ls.le = dot(ls.n, toward) > 0 ? sc->shapes[2 * ls.shape].xyz : (float3)(0);
  ls.pdf = strata_light_pdf(sc, ls.prim, ls.shape, p, ls.q, ls.n);
  return ls;
}
