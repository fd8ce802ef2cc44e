// The scene's queries on lanes (render/vec3_lanes.cl): a ray, a hit or a
// light sample per lane. Surfaces are patches, each tested on its plane:
//  - planes: patch i is planes[4i] = (r0, -r0.v0), planes[4i + 1] =
//    (r1, -r1.v0), planes[4i + 2] = (N, -N.v0), planes[4i + 3] = (bound,
//    as_float(shape), 0, 0), with N its unit normal (e1 x e2 normalized)
//    and r0, r1 the rows that with N invert the matrix of columns
//    (e1, e2, N): a point p has coordinates (u, v) = (r0.p + r0.w,
//    r1.p + r1.w) along e1 and e2 and height N.p + N.w above the plane. The
//    patch is u, v >= 0, u, v <= 1 and u + v <= bound: bound 1 for a
//    triangle, 2 for a parallelogram. A degenerate patch's rows are zero,
//    and no ray meets it.
// In a small scene (`brute`) the nearest hit and occlusion test every
// patch, and every cube's box, against all lanes at once: the first
// npatches patches are parallelograms of two triangles and lone triangles,
// and the six faces of each box follow them (src/render/scene_data.cpp).
// Otherwise the patches are the triangles in the BVH's leaf order, and
// each lane's ray runs the scalar traversal of render/bvh.cl. Either way a
// lane's answer depends on its own ray alone: surfaces are tested in a
// fixed order and a hit must be strictly nearer to replace another.
//
// Lanes that are not live still compute (their values are dropped), so
// every gather index is clamped to a valid entry first.

// Each lane's ray against patch i: the distance to its plane, and whether
// it meets the patch there within (0, tmax).
STRATA_INLINE STRATA_ILANE strata_lanes_patch(__global const float4* planes, uint i, StrataV3 o,
                                              StrataV3 d, STRATA_FLANE tmax, STRATA_FLANE* t) {
  const float4 r0 = planes[4 * i], r1 = planes[4 * i + 1], nz = planes[4 * i + 2];
  const float bound = planes[4 * i + 3].x;
  const STRATA_FLANE dz = nz.x * d.x + nz.y * d.y + nz.z * d.z;
  const STRATA_FLANE oz = nz.x * o.x + nz.y * o.y + nz.z * o.z + nz.w;
  const STRATA_FLANE th = -oz / dz;
  const StrataV3 p = v3_madd(o, th, d);
  const STRATA_FLANE u = r0.x * p.x + r0.y * p.y + r0.z * p.z + r0.w;
  const STRATA_FLANE v = r1.x * p.x + r1.y * p.y + r1.z * p.z + r1.w;
  *t = th;
  return STRATA_MASK(th > 0) & STRATA_MASK(th < tmax) & STRATA_MASK(u >= 0) &
         STRATA_MASK(v >= 0) & STRATA_MASK(u <= 1) & STRATA_MASK(v <= 1) &
         STRATA_MASK(u + v <= bound);
}

// Each lane's ray against box b, a cube's: boxes[4b .. 4b + 2] are the
// rows of its map from world to object space, where it is [-1, 1]^3, and
// boxes[4b + 3].x its first face patch, as_int; its six faces follow in the
// order +z, -z, +x, -x, +y, -y (src/render/scene_data.cpp). A ray meets it
// where it enters (the entry face) or, from inside, where it leaves: the
// lanes that do so within (0, tmax), with the distance and the face's
// patch, as the two-sided triangles of its faces would give them.
STRATA_INLINE STRATA_ILANE strata_lanes_box(__global const float4* boxes, uint b, StrataV3 o,
                                            StrataV3 d, STRATA_FLANE tmax, STRATA_FLANE* t,
                                            STRATA_ILANE* face, bool any_face) {
  const float4 m0 = boxes[4 * b], m1 = boxes[4 * b + 1], m2 = boxes[4 * b + 2];
  const StrataV3 oo = v3(m0.x * o.x + m0.y * o.y + m0.z * o.z + m0.w,
                         m1.x * o.x + m1.y * o.y + m1.z * o.z + m1.w,
                         m2.x * o.x + m2.y * o.y + m2.z * o.z + m2.w);
  const StrataV3 od = v3(m0.x * d.x + m0.y * d.y + m0.z * d.z,
                         m1.x * d.x + m1.y * d.y + m1.z * d.z,
                         m2.x * d.x + m2.y * d.y + m2.z * d.z);
  // As strata_bvh_inverse: no component below 2^-80, so no NaN below.
  const STRATA_FLANE tiny = (STRATA_FLANE)0x1p-80f;
  const StrataV3 inv =
      v3(1.0f / select(od.x, copysign(tiny, od.x), STRATA_MASK(fabs(od.x) < tiny)),
         1.0f / select(od.y, copysign(tiny, od.y), STRATA_MASK(fabs(od.y) < tiny)),
         1.0f / select(od.z, copysign(tiny, od.z), STRATA_MASK(fabs(od.z) < tiny)));
  // Along each axis the ray crosses the face at -1 first where it heads up.
  const STRATA_ILANE up_x = STRATA_MASK(inv.x > 0), up_y = STRATA_MASK(inv.y > 0),
                     up_z = STRATA_MASK(inv.z > 0);
  const STRATA_FLANE lo_x = (-1 - oo.x) * inv.x, hi_x = (1 - oo.x) * inv.x;
  const STRATA_FLANE lo_y = (-1 - oo.y) * inv.y, hi_y = (1 - oo.y) * inv.y;
  const STRATA_FLANE lo_z = (-1 - oo.z) * inv.z, hi_z = (1 - oo.z) * inv.z;
  const STRATA_FLANE near_x = select(hi_x, lo_x, up_x), far_x = select(lo_x, hi_x, up_x);
  const STRATA_FLANE near_y = select(hi_y, lo_y, up_y), far_y = select(lo_y, hi_y, up_y);
  const STRATA_FLANE near_z = select(hi_z, lo_z, up_z), far_z = select(lo_z, hi_z, up_z);
  const STRATA_FLANE tn = fmax(near_x, fmax(near_y, near_z));
  const STRATA_FLANE tf = fmin(far_x, fmin(far_y, far_z));
  const STRATA_ILANE span = STRATA_MASK(tn <= tf);
  const STRATA_ILANE enter = span & STRATA_MASK(tn > 0) & STRATA_MASK(tn < tmax);
  const STRATA_ILANE leave = span & STRATA_MASK(tf > 0) & STRATA_MASK(tf < tmax);
  if (any_face) return enter | leave;
  const STRATA_ILANE from_inside = leave & STRATA_MASK(tn <= 0);
  *t = select(tn, tf, from_inside);
  // The face: its axis, where the distance came from, and its side, the
  // one at -1 where the ray enters heading up or leaves heading down.
  const STRATA_ILANE on_x =
      select(STRATA_MASK(near_x == tn), STRATA_MASK(far_x == tf), from_inside);
  const STRATA_ILANE on_y =
      ~on_x & select(STRATA_MASK(near_y == tn), STRATA_MASK(far_y == tf), from_inside);
  const STRATA_ILANE up = select(select(up_z, up_y, on_y), up_x, on_x);
  const STRATA_ILANE minus = up ^ from_inside;
  const STRATA_ILANE axis =
      select(select((STRATA_ILANE)0, (STRATA_ILANE)4, on_y), (STRATA_ILANE)2, on_x);
  *face = as_int(boxes[4 * b + 3].x) + axis + (minus & 1);
  return enter | from_inside;
}

// Each ray's nearest patch with 0 < t < *t: its index in *prim where one
// is nearer.
STRATA_INLINE void strata_lanes_patches(const Scene* sc, StrataV3 o, StrataV3 d, STRATA_FLANE* t,
                                        STRATA_ILANE* prim) {
  STRATA_FLANE best = *t;
  STRATA_ILANE hit = *prim;
  for (uint i = 0; i < sc->npatches; ++i) {
    STRATA_FLANE th;
    const STRATA_ILANE h = strata_lanes_patch(sc->planes, i, o, d, best, &th);
    best = select(best, th, h);
    hit = select(hit, (STRATA_ILANE)(int)i, h);
  }
  for (uint b = 0; b < sc->nboxes; ++b) {
    STRATA_FLANE th;
    STRATA_ILANE face;
    const STRATA_ILANE h = strata_lanes_box(sc->boxes, b, o, d, best, &th, &face, false);
    best = select(best, th, h);
    hit = select(hit, face, h);
  }
  *t = best;
  *prim = hit;
}

// Whether each ray meets a patch with 0 < t < tmax, for the lanes in
// `want`; the others come back false.
STRATA_INLINE STRATA_ILANE strata_lanes_patches_any(const Scene* sc, StrataV3 o, StrataV3 d,
                                                    STRATA_FLANE tmax, STRATA_ILANE want) {
  STRATA_ILANE hit = (STRATA_ILANE)0;
  for (uint i = 0; i < sc->npatches; ++i) {
    STRATA_FLANE th;
    hit |= strata_lanes_patch(sc->planes, i, o, d, tmax, &th);
    if (!STRATA_ANY(want & ~hit)) break;
  }
  for (uint b = 0; b < sc->nboxes; ++b) {
    STRATA_FLANE th;
    STRATA_ILANE face;
    hit |= strata_lanes_box(sc->boxes, b, o, d, tmax, &th, &face, true);
  }
  return hit & want;
}

// strata_sphere_hit on lanes, each lane's sphere of centre c and radius
// r: the lanes whose ray meets it at a nearer root in (0, *t), which then
// holds it.
STRATA_INLINE STRATA_ILANE strata_lanes_sphere(StrataV3 c, STRATA_FLANE r, StrataV3 o, StrataV3 d,
                                               STRATA_FLANE* t) {
  const StrataV3 oc = v3_sub(o, c);
  const STRATA_FLANE a = v3_dot(d, d), b = v3_dot(oc, d);
  const StrataV3 perp = v3_madd(oc, -(b / a), d);
  const STRATA_FLANE disc = a * (r * r - v3_dot(perp, perp));
  const STRATA_ILANE real_roots = STRATA_MASK(disc >= 0);
  const STRATA_FLANE q = -(b + copysign(sqrt(fmax(disc, 0.0f)), b));
  const STRATA_FLANE cc = v3_dot(oc, oc) - r * r;
  const STRATA_FLANE r0 = cc / q, r1 = q / a;
  const STRATA_ILANE swap = STRATA_MASK(r0 > r1);
  const STRATA_FLANE t0 = select(r0, r1, swap), t1 = select(r1, r0, swap);
  const STRATA_ILANE h0 = real_roots & STRATA_MASK(t0 > 0) & STRATA_MASK(t0 < *t);
  const STRATA_ILANE h1 = real_roots & ~h0 & STRATA_MASK(t1 > 0) & STRATA_MASK(t1 < *t);
  *t = select(select(*t, t1, h1), t0, h0);
  return h0 | h1;
}

typedef struct {
  STRATA_FLANE t;
  STRATA_ILANE prim;  // as Hit's: a triangle, -1 - j for sphere j, STRATA_NO_HIT
} StrataHits;

STRATA_INLINE StrataHits strata_lanes_nearest(const Scene* sc, int brute, StrataV3 o, StrataV3 d,
                                              STRATA_ILANE live) {
  StrataHits h;
  h.t = (STRATA_FLANE)INFINITY;
  h.prim = (STRATA_ILANE)STRATA_NO_HIT;
  if (brute) {
    strata_lanes_patches(sc, o, d, &h.t, &h.prim);
    for (uint j = 0; j < sc->nspheres; ++j) {
      const STRATA_ILANE s = strata_lanes_sphere(v3_splat(sc->spheres[2 * j].xyz),
                                                 (STRATA_FLANE)sc->spheres[2 * j].w, o, d, &h.t);
      h.prim = select(h.prim, (STRATA_ILANE)(-1 - (int)j), s);
    }
    return h;
  }
  float ox[STRATA_WIDTH], oy[STRATA_WIDTH], oz[STRATA_WIDTH];
  float dx[STRATA_WIDTH], dy[STRATA_WIDTH], dz[STRATA_WIDTH], t[STRATA_WIDTH];
  int on[STRATA_WIDTH], prim[STRATA_WIDTH];
  STRATA_STORE(o.x, ox);
  STRATA_STORE(o.y, oy);
  STRATA_STORE(o.z, oz);
  STRATA_STORE(d.x, dx);
  STRATA_STORE(d.y, dy);
  STRATA_STORE(d.z, dz);
  STRATA_STORE(live, on);
  for (int l = 0; l < STRATA_WIDTH; ++l) {
    Hit one;
    one.t = INFINITY;
    one.prim = STRATA_NO_HIT;
    if (on[l])
      one = strata_nearest(sc, (float3)(ox[l], oy[l], oz[l]), (float3)(dx[l], dy[l], dz[l]),
                           INFINITY);
    t[l] = one.t;
    prim[l] = one.prim;
  }
  h.t = STRATA_LOAD(t);
  h.prim = STRATA_LOAD(prim);
  return h;
}

// Whether each lane in `want` is blocked within (0, tmax); others: false.
STRATA_INLINE STRATA_ILANE strata_lanes_occluded(const Scene* sc, int brute, StrataV3 o,
                                                 StrataV3 d, STRATA_FLANE tmax,
                                                 STRATA_ILANE want) {
  if (brute) {
    STRATA_ILANE blocked = (STRATA_ILANE)0;
    for (uint j = 0; j < sc->nspheres; ++j) {
      STRATA_FLANE t = tmax;
      blocked |= strata_lanes_sphere(v3_splat(sc->spheres[2 * j].xyz),
                                     (STRATA_FLANE)sc->spheres[2 * j].w, o, d, &t);
    }
    return blocked | strata_lanes_patches_any(sc, o, d, tmax, want & ~blocked);
  }
  float ox[STRATA_WIDTH], oy[STRATA_WIDTH], oz[STRATA_WIDTH];
  float dx[STRATA_WIDTH], dy[STRATA_WIDTH], dz[STRATA_WIDTH], tm[STRATA_WIDTH];
  int on[STRATA_WIDTH];
  STRATA_STORE(o.x, ox);
  STRATA_STORE(o.y, oy);
  STRATA_STORE(o.z, oz);
  STRATA_STORE(d.x, dx);
  STRATA_STORE(d.y, dy);
  STRATA_STORE(d.z, dz);
  STRATA_STORE(tmax, tm);
  STRATA_STORE(want, on);
  for (int l = 0; l < STRATA_WIDTH; ++l)
    on[l] = on[l] && strata_occluded(sc, (float3)(ox[l], oy[l], oz[l]),
                                     (float3)(dx[l], dy[l], dz[l]), tm[l])
                ? -1
                : 0;
  return STRATA_LOAD(on) & want;
}

// The shape of each lane's sphere -1 - j (prim < 0) or, where prim >= 0,
// of triangle prim (`tris`) or patch prim.
STRATA_INLINE STRATA_ILANE strata_lanes_shape(const Scene* sc, STRATA_ILANE prim, bool tris) {
  const STRATA_ILANE is_tri = STRATA_MASK(prim >= 0);
  const STRATA_ILANE tri = select((STRATA_ILANE)0, prim, is_tri);
  const STRATA_ILANE s =
      tris ? STRATA_GATHER_AS(STRATA_ILANE, sc->tri_shape, tri)
           : STRATA_AS(int, strata_gather_w(sc->planes, 4 * tri + 3, 1));
  if (sc->nspheres == 0) return s;
  const STRATA_ILANE sph = select(-1 - prim, (STRATA_ILANE)0, is_tri);
  __global const int* sw = (__global const int*)sc->spheres;
  const STRATA_ILANE ss = STRATA_GATHER_AS(STRATA_ILANE, sw, 8 * sph + 4);
  return select(ss, s, is_tri);
}

// The unit geometric normal at point p of each lane's primitive (a patch
// or a sphere), flipped where its shape says.
STRATA_INLINE StrataV3 strata_lanes_normal(const Scene* sc, STRATA_ILANE prim, StrataV3 p,
                                           STRATA_ILANE shape) {
  const STRATA_FLANE sign = strata_gather_w(sc->shapes, 2 * shape + 1, 1);
  const STRATA_ILANE is_tri = STRATA_MASK(prim >= 0);
  StrataV3 n = v3_gather(sc->planes, 4 * select((STRATA_ILANE)0, prim, is_tri) + 2);
  if (sc->nspheres > 0 && STRATA_ANY(~is_tri)) {
    const STRATA_ILANE sph = select(-1 - prim, (STRATA_ILANE)0, is_tri);
    const StrataV3 c = v3_gather(sc->spheres, 2 * sph);
    n = v3_select(v3_normalize(v3_sub(p, c)), n, is_tri);
  }
  return v3_scale(n, sign);
}

// strata_cone_width on lanes; *cos_max is -1 inside the sphere.
STRATA_INLINE STRATA_FLANE strata_lanes_cone_width(StrataV3 c, STRATA_FLANE r, StrataV3 p,
                                                   STRATA_FLANE* cos_max) {
  const StrataV3 pc = v3_sub(c, p);
  const STRATA_FLANE d2 = v3_dot(pc, pc), r2 = r * r;
  const STRATA_ILANE inside = STRATA_MASK(d2 <= r2 * 1.0001f);
  const STRATA_FLANE sin2 = r2 / d2;
  const STRATA_FLANE cm = sqrt(fmax(1 - sin2, 0.0f));
  *cos_max = select(cm, (STRATA_FLANE)-1, inside);
  return select(sin2 / (1 + cm), (STRATA_FLANE)2, inside);
}

// strata_light_pdf on lanes.
STRATA_INLINE STRATA_FLANE strata_lanes_light_pdf(const Scene* sc, STRATA_ILANE prim,
                                                  STRATA_ILANE shape, StrataV3 p, StrataV3 q,
                                                  StrataV3 n) {
  const STRATA_FLANE pick = strata_gather_w(sc->shapes, 2 * shape + 1, 0);
  const StrataV3 pq = v3_sub(q, p);
  const STRATA_FLANE d2 = v3_dot(pq, pq);
  const STRATA_FLANE cos_l = fabs(v3_dot(n, pq)) * rsqrt(d2);
  const STRATA_FLANE by_area = pick * d2 / fmax(cos_l, 1e-12f);
  const STRATA_ILANE is_tri = STRATA_MASK(prim >= 0);
  if (sc->nspheres == 0 || !STRATA_ANY(~is_tri)) return by_area;
  const STRATA_ILANE sph = select(-1 - prim, (STRATA_ILANE)0, is_tri);
  const StrataV3 c = v3_gather(sc->spheres, 2 * sph);
  const STRATA_FLANE r = strata_gather_w(sc->spheres, 2 * sph, 3);
  STRATA_FLANE cos_max;
  const STRATA_FLANE width = strata_lanes_cone_width(c, r, p, &cos_max);
  const STRATA_FLANE sphere = select(pick / (2 * M_PI_F * width),
                                     by_area / (4 * M_PI_F * r * r), STRATA_MASK(cos_max < 0));
  return select(sphere, by_area, is_tri);
}

// strata_frame on lanes.
STRATA_INLINE void strata_lanes_frame(StrataV3 n, StrataV3* t, StrataV3* b) {
  const STRATA_FLANE sign = copysign((STRATA_FLANE)1.0f, n.z);
  const STRATA_FLANE a = -1.0f / (sign + n.z);
  const STRATA_FLANE c = n.x * n.y * a;
  *t = v3(1 + sign * n.x * n.x * a, sign * c, -sign * n.x);
  *b = v3(c, sign + n.y * n.y * a, -n.y);
}

typedef struct {
  StrataV3 q, n, le;
  STRATA_FLANE pdf;
} StrataLightSamples;

// strata_sample_light on lanes: the emitter by u.z, a point on it by u.xy.
STRATA_INLINE StrataLightSamples strata_lanes_sample_light(const Scene* sc, StrataV3 p,
                                                           STRATA_FLANE ux, STRATA_FLANE uy,
                                                           STRATA_FLANE uz) {
  // The first cdf entry above u.z, by bisection in step over the lanes.
  STRATA_ILANE lo = (STRATA_ILANE)0, hi = (STRATA_ILANE)(int)(sc->nlights - 1);
  for (uint span = sc->nlights - 1; span > 0; span /= 2) {
    const STRATA_ILANE mid = (lo + hi) / 2;
    const STRATA_ILANE above =
        STRATA_MASK(STRATA_GATHER_AS(STRATA_FLANE, sc->light_cdf, mid) > uz);
    const STRATA_ILANE open = STRATA_MASK(lo < hi);
    hi = select(hi, mid, open & above);
    lo = select(lo, mid + 1, open & ~above);
  }
  // A bisection of n entries ends within ceil(log2 n) steps; the loop
  // above takes floor(log2 (n - 1)) + 1, which is as many.
  StrataLightSamples ls;
  const STRATA_ILANE prim = STRATA_GATHER_AS(STRATA_ILANE, sc->light_prim, lo);
  const STRATA_ILANE shape = strata_lanes_shape(sc, prim, true);
  const STRATA_ILANE is_tri = STRATA_MASK(prim >= 0);
  const STRATA_ILANE tri = 3 * select((STRATA_ILANE)0, prim, is_tri);
  const StrataV3 v0 = v3_gather(sc->tris, tri), e1 = v3_gather(sc->tris, tri + 1),
                 e2 = v3_gather(sc->tris, tri + 2);
  const STRATA_FLANE su = sqrt(ux);
  ls.q = v3_madd(v3_madd(v0, su * (1 - uy), e1), su * uy, e2);
  ls.n = v3_normalize(v3(e1.y * e2.z - e1.z * e2.y, e1.z * e2.x - e1.x * e2.z,
                         e1.x * e2.y - e1.y * e2.x));
  if (sc->nspheres > 0 && STRATA_ANY(~is_tri)) {
    const STRATA_ILANE sph = select(-1 - prim, (STRATA_ILANE)0, is_tri);
    const StrataV3 c = v3_gather(sc->spheres, 2 * sph);
    const STRATA_FLANE r = strata_gather_w(sc->spheres, 2 * sph, 3);
    STRATA_FLANE cos_max;
    const STRATA_FLANE width = strata_lanes_cone_width(c, r, p, &cos_max);
    STRATA_FLANE cphi;
    const STRATA_FLANE sphi = strata_sincos_turn(uy, &cphi);
    // Inside: uniform by area.
    const STRATA_FLANE z = 1 - 2 * ux, rz = sqrt(fmax(0.0f, 1 - z * z));
    const StrataV3 on_area = v3_add(c, v3_scale(v3(rz * cphi, rz * sphi, z), r));
    // Outside: a direction in the cone, then where it meets the sphere.
    const STRATA_FLANE one_minus_cos = ux * width;
    const STRATA_FLANE cos_t = 1 - one_minus_cos;
    const STRATA_FLANE sin_t = sqrt(fmax(0.0f, one_minus_cos * (2 - one_minus_cos)));
    const StrataV3 w = v3_normalize(v3_sub(c, p));
    StrataV3 t, b;
    strata_lanes_frame(w, &t, &b);
    const StrataV3 dir =
        v3_madd(v3_madd(v3_scale(w, cos_t), sin_t * cphi, t), sin_t * sphi, b);
    STRATA_FLANE th = (STRATA_FLANE)INFINITY;
    const STRATA_ILANE met = strata_lanes_sphere(c, r, p, dir, &th);
    th = select(v3_dot(v3_sub(c, p), dir), th, met);  // grazing: the tangent point
    const StrataV3 in_cone = v3_madd(p, th, dir);
    const StrataV3 qs = v3_select(in_cone, on_area, STRATA_MASK(cos_max < 0));
    ls.q = v3_select(qs, ls.q, is_tri);
    ls.n = v3_select(v3_normalize(v3_sub(ls.q, c)), ls.n, is_tri);
  }
  ls.n = v3_scale(ls.n, strata_gather_w(sc->shapes, 2 * shape + 1, 1));
  const StrataV3 le = v3_gather(sc->shapes, 2 * shape);
  ls.le = v3_select(v3_splat((float3)(0)), le, STRATA_MASK(v3_dot(ls.n, v3_sub(p, ls.q)) > 0));
  ls.pdf = strata_lanes_light_pdf(sc, prim, shape, p, ls.q, ls.n);
  return ls;
}
