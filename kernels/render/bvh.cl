// Ray queries against a triangle BVH built on the host (src/scene/bvh.cpp,
// buffers from src/scene/triangle_bvh.cpp):
//   nodes: node k is nodes[2k] = (lo.xyz, as_float(offset)) and
//          nodes[2k+1] = (hi.xyz, as_float(count)); count 0: an interior
//          node, children k + 1 and offset; else a leaf of triangles
//          offset .. offset + count - 1.
//   tris:  triangle i (leaf order) is tris[3i] = (v0, 0),
//          tris[3i+1] = (e1 = v1 - v0, 0), tris[3i+2] = (e2 = v2 - v0, 0).
// Triangles are two-sided; what a back hit means is the caller's to decide,
// and so is self-intersection (offset the origin). Plain functions, no
// program-scope state, for any kernel to call: bvh_nearest and bvh_occluded
// for one ray, bvh_nearest16 for 16 coherent rays (at the end).

// The host's kBvhMaxDepth (src/scene/bvh.hpp): a traversal keeps at most
// one pending node per level, and no leaf lies deeper.
#define STRATA_BVH_STACK 64

// 1 + 2 gamma(3), gamma(n) = n u / (1 - n u), u = 2^-24, rounded up to
// 1 + 4 ulp: the factor on a box's exit distance that makes the float slab
// test conservative (T. Ize, "Robust BVH ray traversal", JCGT 2(2), 2013),
// so a ray that grazes a flat box (an axis-aligned triangle's) still
// enters it.
#define STRATA_BVH_EXIT_PAD 1.00000048f

// min and max without fmin's and fmax's care for NaN, which costs a compare
// and a blend each on the CPU: the slab distances here are never NaN.
#define STRATA_BVH_MIN(a, b) ((a) < (b) ? (a) : (b))
#define STRATA_BVH_MAX(a, b) ((a) > (b) ? (a) : (b))

// 1 / d with components below 2^-80 in magnitude replaced by +-2^-80
// (sign kept): a zero component's inverse would be infinite, and
// (lo - o) * inf is NaN when the origin lies on that slab's plane. With the
// stand-in every product is finite or +-inf, never NaN, and the direction
// moves by at most 2^-80 per unit of t.
float3 strata_bvh_inverse(float3 d) {
  const float3 tiny = (float3)(0x1p-80f);
  return 1.0f / select(d, copysign(tiny, d), isless(fabs(d), tiny));
}

// Whether the ray enters the box of node k within (0, tmax); *enter is the
// entry distance (0 when the origin is inside). The near plane of each slab
// is picked by the direction's sign (neg: -1 where inv < 0), so an empty box
// (lo > hi, the tree of no triangles) is missed by every ray.
bool strata_bvh_box(__global const float4* nodes, uint k, float3 o, float3 inv, int3 neg,
                    float tmax, float* enter) {
  const float3 lo = nodes[2 * k].xyz, hi = nodes[2 * k + 1].xyz;
  const float3 tn = (select(lo, hi, neg) - o) * inv;
  const float3 tf = (select(hi, lo, neg) - o) * inv;
  const float t0 = STRATA_BVH_MAX(STRATA_BVH_MAX(tn.x, tn.y), STRATA_BVH_MAX(tn.z, 0.0f));
  const float t1 =
      STRATA_BVH_MIN(STRATA_BVH_MIN(STRATA_BVH_MIN(tf.x, tf.y), tf.z) * STRATA_BVH_EXIT_PAD, tmax);
  *enter = t0;
  return t0 <= t1;
}

// Moller and Trumbore, "Fast, minimum storage ray-triangle intersection",
// JGT 2(1), 1997, two-sided: the distance t of the hit with 0 < t < tmax,
// with barycentrics *b1, *b2 of v1 and v2, or a miss (returns false). A ray
// parallel to the plane has det 0, so inf or NaN barycentrics, which every
// comparison below rejects: no branch on det.
bool strata_bvh_triangle(__global const float4* tris, uint i, float3 o, float3 d, float tmax,
                         float* t, float* b1, float* b2) {
  const float3 v0 = tris[3 * i].xyz, e1 = tris[3 * i + 1].xyz, e2 = tris[3 * i + 2].xyz;
  const float3 p = cross(d, e2);
  const float inv_det = 1.0f / dot(e1, p);
  const float3 s = o - v0;
  const float u = dot(s, p) * inv_det;
  const float3 q = cross(s, e1);
  const float v = dot(d, q) * inv_det;
  const float th = dot(e2, q) * inv_det;
  if (!(u >= 0.0f && v >= 0.0f && u + v <= 1.0f && th > 0.0f && th < tmax)) return false;
  *t = th;
  *b1 = u;
  *b2 = v;
  return true;
}

// The nearest hit with 0 < t < *t: returns its leaf-order triangle index
// and sets *t, *b1, *b2; or -1, leaving them. Children are visited nearer
// box first, and a pending node whose box starts beyond the nearest hit so
// far is dropped when popped.
int bvh_nearest(__global const float4* nodes, __global const float4* tris, float3 o, float3 d,
                float* t, float* b1, float* b2) {
  const float3 inv = strata_bvh_inverse(d);
  const int3 neg = isless(inv, (float3)(0.0f));
  float best = *t, enter0, enter1;
  int hit = -1;
  if (!strata_bvh_box(nodes, 0, o, inv, neg, best, &enter0)) return -1;
  uint stack[STRATA_BVH_STACK];
  float stack_enter[STRATA_BVH_STACK];
  int sp = 0;
  uint k = 0;
  for (;;) {
    const uint offset = as_uint(nodes[2 * k].w), count = as_uint(nodes[2 * k + 1].w);
    if (count == 0) {
      const uint c0 = k + 1, c1 = offset;
      const bool h0 = strata_bvh_box(nodes, c0, o, inv, neg, best, &enter0);
      const bool h1 = strata_bvh_box(nodes, c1, o, inv, neg, best, &enter1);
      if (h0 && h1) {
        const bool first_near = enter0 <= enter1;
        stack[sp] = first_near ? c1 : c0;
        stack_enter[sp] = first_near ? enter1 : enter0;
        ++sp;
        k = first_near ? c0 : c1;
        continue;
      }
      if (h0 || h1) {
        k = h0 ? c0 : c1;
        continue;
      }
    } else {
      for (uint i = offset; i < offset + count; ++i) {
        if (strata_bvh_triangle(tris, i, o, d, best, &best, b1, b2)) hit = (int)i;
      }
    }
    // Pop the next pending node the ray can still reach before `best`.
    for (;;) {
      if (sp == 0) {
        if (hit >= 0) *t = best;
        return hit;
      }
      --sp;
      if (stack_enter[sp] <= best) break;
    }
    k = stack[sp];
  }
}

// Whether any triangle is hit with 0 < t < tmax; stops at the first found.
bool bvh_occluded(__global const float4* nodes, __global const float4* tris, float3 o, float3 d,
                  float tmax) {
  const float3 inv = strata_bvh_inverse(d);
  const int3 neg = isless(inv, (float3)(0.0f));
  float enter, t, b1, b2;
  if (!strata_bvh_box(nodes, 0, o, inv, neg, tmax, &enter)) return false;
  uint stack[STRATA_BVH_STACK];
  int sp = 0;
  uint k = 0;
  for (;;) {
    const uint offset = as_uint(nodes[2 * k].w), count = as_uint(nodes[2 * k + 1].w);
    if (count == 0) {
      const uint c0 = k + 1, c1 = offset;
      const bool h0 = strata_bvh_box(nodes, c0, o, inv, neg, tmax, &enter);
      const bool h1 = strata_bvh_box(nodes, c1, o, inv, neg, tmax, &enter);
      if (h0 && h1) stack[sp++] = c1;
      if (h0 || h1) {
        k = h0 ? c0 : c1;
        continue;
      }
    } else {
      for (uint i = offset; i < offset + count; ++i) {
        if (strata_bvh_triangle(tris, i, o, d, tmax, &t, &b1, &b2)) return true;
      }
    }
    if (sp == 0) return false;
    k = stack[--sp];
  }
}

// ---- 16 rays at once ----
//
// bvh_nearest16 traces 16 rays as float16 lanes, a packet (I. Wald, P.
// Slusallek, C. Benthin, M. Wagner, "Interactive rendering with coherent
// ray tracing", Eurographics 2001): a node is visited when any lane's ray
// enters its box, and each visit and triangle test serves all 16 rays in
// the CPU's vector units, which the scalar traversal leaves idle (PoCL
// vectorises across work-items only code without loops and branches). It
// pays where the rays are coherent, as a camera's are in tiles of 4 x 4
// pixels, and loses where they scatter, since the packet then visits the
// union of the rays' paths; so bvh_nearest stays the default.
// bench/bvh_rays measures both.

// A packet's rays, with their inverse directions and signs.
typedef struct {
  float16 ox, oy, oz, dx, dy, dz;
  float16 ix, iy, iz;
  int16 nx, ny, nz;  // -1 where the inverse is negative
} StrataBvhRays16;

StrataBvhRays16 strata_bvh_rays16(float16 ox, float16 oy, float16 oz, float16 dx, float16 dy,
                                  float16 dz) {
  const float16 tiny = (float16)(0x1p-80f);
  StrataBvhRays16 r;
  r.ox = ox;
  r.oy = oy;
  r.oz = oz;
  r.dx = dx;
  r.dy = dy;
  r.dz = dz;
  r.ix = 1.0f / select(dx, copysign(tiny, dx), isless(fabs(dx), tiny));
  r.iy = 1.0f / select(dy, copysign(tiny, dy), isless(fabs(dy), tiny));
  r.iz = 1.0f / select(dz, copysign(tiny, dz), isless(fabs(dz), tiny));
  r.nx = isless(r.ix, (float16)(0.0f));
  r.ny = isless(r.iy, (float16)(0.0f));
  r.nz = isless(r.iz, (float16)(0.0f));
  return r;
}

// The lanes whose ray enters node k's box within (0, tmax).
int16 strata_bvh_box16(__global const float4* nodes, uint k, const StrataBvhRays16* r,
                       float16 tmax) {
  const float4 lo = nodes[2 * k], hi = nodes[2 * k + 1];
  const float16 lx = (float16)(lo.x), ly = (float16)(lo.y), lz = (float16)(lo.z);
  const float16 hx = (float16)(hi.x), hy = (float16)(hi.y), hz = (float16)(hi.z);
  const float16 tnx = (select(lx, hx, r->nx) - r->ox) * r->ix;
  const float16 tny = (select(ly, hy, r->ny) - r->oy) * r->iy;
  const float16 tnz = (select(lz, hz, r->nz) - r->oz) * r->iz;
  const float16 tfx = (select(hx, lx, r->nx) - r->ox) * r->ix;
  const float16 tfy = (select(hy, ly, r->ny) - r->oy) * r->iy;
  const float16 tfz = (select(hz, lz, r->nz) - r->oz) * r->iz;
  const float16 zero = (float16)(0.0f);
  const float16 t0 = STRATA_BVH_MAX(STRATA_BVH_MAX(tnx, tny), STRATA_BVH_MAX(tnz, zero));
  const float16 t1 =
      STRATA_BVH_MIN(STRATA_BVH_MIN(STRATA_BVH_MIN(tfx, tfy), tfz) * STRATA_BVH_EXIT_PAD, tmax);
  return islessequal(t0, t1);
}

// Moller-Trumbore on 16 rays at once: the lanes that hit triangle i with
// 0 < t < tmax, and their t, b1, b2.
int16 strata_bvh_triangle16(__global const float4* tris, uint i, const StrataBvhRays16* r,
                            float16 tmax, float16* t, float16* b1, float16* b2) {
  const float4 v0 = tris[3 * i], e1 = tris[3 * i + 1], e2 = tris[3 * i + 2];
  const float16 px = r->dy * e2.z - r->dz * e2.y;
  const float16 py = r->dz * e2.x - r->dx * e2.z;
  const float16 pz = r->dx * e2.y - r->dy * e2.x;
  const float16 inv_det = 1.0f / (e1.x * px + e1.y * py + e1.z * pz);
  const float16 sx = r->ox - v0.x, sy = r->oy - v0.y, sz = r->oz - v0.z;
  const float16 u = (sx * px + sy * py + sz * pz) * inv_det;
  const float16 qx = sy * e1.z - sz * e1.y;
  const float16 qy = sz * e1.x - sx * e1.z;
  const float16 qz = sx * e1.y - sy * e1.x;
  const float16 v = (r->dx * qx + r->dy * qy + r->dz * qz) * inv_det;
  *t = (e2.x * qx + e2.y * qy + e2.z * qz) * inv_det;
  *b1 = u;
  *b2 = v;
  return isgreaterequal(u, 0.0f) & isgreaterequal(v, 0.0f) & islessequal(u + v, 1.0f) &
         isgreater(*t, 0.0f) & isless(*t, tmax);
}

// The order of a node's children for a packet, which has no one entry
// distance: the first child first when its centre lies behind the second's
// along lane 0's direction.
bool strata_bvh_first_is_near(__global const float4* nodes, uint c0, uint c1, float3 d) {
  const float3 m0 = nodes[2 * c0].xyz + nodes[2 * c0 + 1].xyz;
  const float3 m1 = nodes[2 * c1].xyz + nodes[2 * c1 + 1].xyz;
  return dot(m1 - m0, d) >= 0.0f;
}

// bvh_nearest for 16 rays: lane l of the result is ray l's triangle or -1,
// with *t, *b1, *b2 updated in the lanes that hit. A node's box is tested
// when the node is reached, against every lane's nearest hit so far, so a
// pending node need not carry its entry distance.
int16 bvh_nearest16(__global const float4* nodes, __global const float4* tris, float16 ox,
                    float16 oy, float16 oz, float16 dx, float16 dy, float16 dz, float16* t,
                    float16* b1, float16* b2) {
  const StrataBvhRays16 r = strata_bvh_rays16(ox, oy, oz, dx, dy, dz);
  const float3 d0 = (float3)(dx.s0, dy.s0, dz.s0);
  float16 best = *t, u = *b1, v = *b2;
  int16 hit = (int16)(-1);
  uint stack[STRATA_BVH_STACK];
  int sp = 0;
  uint k = 0;
  for (;;) {
    if (any(strata_bvh_box16(nodes, k, &r, best))) {
      const uint offset = as_uint(nodes[2 * k].w), count = as_uint(nodes[2 * k + 1].w);
      if (count == 0) {
        const uint c0 = k + 1, c1 = offset;
        const bool first = strata_bvh_first_is_near(nodes, c0, c1, d0);
        stack[sp++] = first ? c1 : c0;
        k = first ? c0 : c1;
        continue;
      }
      for (uint i = offset; i < offset + count; ++i) {
        float16 th, bu, bv;
        const int16 h = strata_bvh_triangle16(tris, i, &r, best, &th, &bu, &bv);
        best = select(best, th, h);
        u = select(u, bu, h);
        v = select(v, bv, h);
        hit = select(hit, (int16)((int)i), h);
      }
    }
    if (sp == 0) break;
    k = stack[--sp];
  }
  *t = best;
  *b1 = u;
  *b2 = v;
  return hit;
}
