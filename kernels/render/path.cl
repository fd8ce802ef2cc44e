// Path tracing on lanes (common/lanes.cl): a work-item holds STRATA_WIDTH
// consecutive pixels, one per lane, and each lane traces its pixel's
// samples [first, end) in order, a path at a time, merging each into the
// pixel's running moments (Welford's update, in double) when it ends. A
// lane whose path ends starts its pixel's next sample in the same step, so
// the lanes stay busy until their pixels run out of samples; all the
// arithmetic of a step is vector arithmetic over the lanes, masked where
// they part ways. PoCL vectorizes across work-items only code without
// calls or loops, which a path tracer is not, so the lanes are explicit.
//
// A sample is a path from the camera through its pixel (box filter: a
// sample lands in its own pixel only), with next-event estimation of the
// area lights and BSDF sampling combined by the power heuristic, and
// Russian roulette from rr_depth on; its uniforms are render/points.cl's
// for its (pixel, sample, block). Everything a lane computes depends on
// its own pixel and sample alone (render/scene_lanes.cl), and a pixel's
// samples merge one by one in order, so the bits do not depend on passes,
// work-groups, shards or which pixels share a work-item.

// The lanes' pixel moments, STRATA_PIXEL_* of common/shared.h.
typedef struct {
  STRATA_DLANE n, mean[4], m2[4], nonfinite;
} StrataMoments;

STRATA_INLINE STRATA_FLANE strata_lanes_power2(STRATA_FLANE a, STRATA_FLANE b) {
  const STRATA_FLANE a2 = a * a;
  return a2 / (a2 + b * b);
}

STRATA_INLINE StrataV3 strata_lanes_offset(StrataV3 p, StrataV3 n, StrataV3 toward) {
  const STRATA_FLANE eps = 1e-4f * (1 + fmax(fabs(p.x), fmax(fabs(p.y), fabs(p.z))));
  return v3_madd(p, select(-eps, eps, STRATA_MASK(v3_dot(n, toward) > 0)), n);
}

// strata_pixel_done on lanes.
STRATA_INLINE STRATA_ILANE strata_lanes_pixel_done(const StrataMoments* m, float target,
                                                   uint min_spp) {
  if (target <= 0) return (STRATA_ILANE)0;
  const STRATA_DLANE var_mean = m->m2[3] / ((m->n - 1) * m->n);
  const double t2 = (double)target * (double)target;
  const STRATA_LLANE done = (m->n + m->nonfinite >= (double)min_spp) & (m->n >= 2) &
                            (var_mean <= t2 * m->mean[3] * m->mean[3]);
  return STRATA_CONVERT(int, done);
}

// One path in progress per lane.
typedef struct {
  StrataV3 o, d;            // the ray of the next segment
  StrataV3 L, beta;         // radiance gathered, throughput
  StrataV3 prev_p;          // the vertex the ray leaves
  STRATA_FLANE eta_scale;   // the radiance scaling of refractions, undone for roulette
  STRATA_FLANE prev_pdf;    // the last BSDF sample's solid-angle density
  STRATA_ILANE prev_delta;  // the last bounce was specular (or the camera's)
  STRATA_ILANE depth;
} StrataPaths;

__kernel void strata_render(
    __global const float4* tris, __global const int* tri_shape, uint ntris,
    __global const float4* nodes, __global const float4* spheres, uint nspheres,
    __global const float4* shapes, __global const float4* materials,
    __global const float* light_cdf, __global const int* light_prim, uint nlights,
    float4 cam_origin, float4 cam_forward, float4 cam_right, float4 cam_up, int4 settings,
    float4 background, uint width, uint height, uint first_pixel, uint pixels, uint first,
    uint end, uint spp, uint stream, uint k0, uint k1, float target, uint min_spp,
    __global double* state, __global const float4* planes, uint npatches,
    __global const float4* boxes, uint nboxes, int brute) {
  const uint g = get_global_id(0);
  if (g * STRATA_WIDTH >= pixels) return;
  Scene sc;
  sc.tris = tris;
  sc.tri_shape = tri_shape;
  sc.ntris = ntris;
  sc.nodes = nodes;
  sc.spheres = spheres;
  sc.nspheres = nspheres;
  sc.shapes = shapes;
  sc.materials = materials;
  sc.light_cdf = light_cdf;
  sc.light_prim = light_prim;
  sc.nlights = nlights;
  sc.planes = planes;
  sc.npatches = npatches;
  sc.boxes = boxes;
  sc.nboxes = nboxes;
  const int max_depth = settings.x, rr_depth = settings.y, nee = settings.z && nlights > 0;
  const int sampler = settings.w;

  const STRATA_ULANE slot = g * STRATA_WIDTH + STRATA_IOTA;
  const STRATA_ILANE valid = STRATA_MASK(slot < pixels);
  const STRATA_ULANE pixel = first_pixel + slot;
  const STRATA_ULANE py = STRATA_CONVERT(uint, STRATA_CONVERT(double, pixel) / (double)width);
  const STRATA_FLANE fx = STRATA_CONVERT(float, pixel - py * width);
  const STRATA_FLANE fy = STRATA_CONVERT(float, py);

  // The moments, lane by lane (a lane past the last pixel reads the last).
  StrataMoments m;
  {
    double w[STRATA_PIXEL_WORDS][STRATA_WIDTH];
    for (int l = 0; l < STRATA_WIDTH; ++l) {
      __global const double* s =
          state + (size_t)min(g * STRATA_WIDTH + l, pixels - 1) * STRATA_PIXEL_WORDS;
      for (int j = 0; j < STRATA_PIXEL_WORDS; ++j) w[j][l] = s[j];
    }
    m.n = STRATA_LOAD(w[STRATA_PIXEL_N]);
    for (int c = 0; c < 4; ++c) {
      m.mean[c] = STRATA_LOAD(w[STRATA_PIXEL_MEAN + c]);
      m.m2[c] = STRATA_LOAD(w[STRATA_PIXEL_M2 + c]);
    }
    m.nonfinite = STRATA_LOAD(w[STRATA_PIXEL_NONFINITE]);
  }

  // Blocks 0 .. 2 max_depth - 2 are the most a path draws.
  StrataSeedCache seeds;
  strata_render_fill_seeds(
      &seeds,
      sampler == STRATA_SAMPLER_PLAIN ? 0
      : max_depth >= 0 ? min((uint)STRATA_SEED_BLOCKS, (uint)max(1, 2 * max_depth - 1))
                       : STRATA_SEED_BLOCKS,
      pixel, stream, k0, k1);

  const StrataV3 origin = v3_splat(cam_origin.xyz);
  StrataPaths P;
  P.o = P.d = P.L = P.beta = P.prev_p = origin;
  P.eta_scale = P.prev_pdf = (STRATA_FLANE)0;
  P.prev_delta = P.depth = (STRATA_ILANE)0;
  STRATA_ULANE k = (STRATA_ULANE)first;
  STRATA_ILANE start =
      valid & STRATA_MASK(k < end) & ~strata_lanes_pixel_done(&m, target, min_spp);
  STRATA_ILANE active = (STRATA_ILANE)0;
  while (STRATA_ANY(start | active)) {
    // Lanes in `start` begin sample k of their pixel at the camera.
    if (STRATA_ANY(start)) {
      const StrataUniforms4 uc =
          strata_render_cached_uniforms(sampler, &seeds, pixel, min(k, spp - 1), spp,
                                        (STRATA_ULANE)STRATA_RENDER_CAMERA_BLOCK, stream, k0, k1);
      const STRATA_FLANE sx = 2 * (fx + uc.x) / (float)width - 1;
      const STRATA_FLANE sy = 1 - 2 * (fy + uc.y) / (float)height;
      const StrataV3 d = v3_normalize(v3_madd(v3_madd(v3_splat(cam_forward.xyz), sx,
                                                      v3_splat(cam_right.xyz)),
                                              sy, v3_splat(cam_up.xyz)));
      P.o = v3_select(P.o, origin, start);
      P.d = v3_select(P.d, d, start);
      P.L = v3_select(P.L, v3_splat((float3)(0)), start);
      P.beta = v3_select(P.beta, v3_splat((float3)(1)), start);
      P.prev_p = v3_select(P.prev_p, origin, start);
      P.eta_scale = select(P.eta_scale, (STRATA_FLANE)1, start);
      P.prev_pdf = select(P.prev_pdf, (STRATA_FLANE)0, start);
      P.prev_delta |= start;
      P.depth = select(P.depth, (STRATA_ILANE)0, start);
      active |= start;
    }

    // One segment of every active path. `live` narrows as paths end.
    STRATA_ILANE live = active;
    const StrataHits h = strata_lanes_nearest(&sc, brute, P.o, P.d, live);
    const STRATA_ILANE missed = STRATA_MASK(h.prim == STRATA_NO_HIT);
    // Not a light NEE samples: BSDF sampling alone.
    P.L = v3_select(P.L, v3_add(P.L, v3_mul(P.beta, v3_splat(background.xyz))), live & missed);
    live &= ~missed;
    const STRATA_ILANE prim = select((STRATA_ILANE)0, h.prim, live);
    const StrataV3 p = v3_madd(P.o, h.t, P.d);
    const STRATA_ILANE shape =
        select((STRATA_ILANE)0, strata_lanes_shape(&sc, prim, false), live);
    const StrataV3 n = strata_lanes_normal(&sc, prim, p, shape);
    const StrataV3 wo = v3_neg(P.d);
    const STRATA_FLANE cos_o = v3_dot(n, wo);
    const StrataV3 le = v3_gather(shapes, 2 * shape);
    const STRATA_ILANE seen = live & STRATA_MASK(cos_o > 0) & v3_any_positive(le);
    if (STRATA_ANY(seen)) {
      STRATA_FLANE w = (STRATA_FLANE)1;
      const STRATA_ILANE weigh = seen & ~P.prev_delta;
      if (nee && STRATA_ANY(weigh))
        w = select(w,
                   strata_lanes_power2(P.prev_pdf,
                                       strata_lanes_light_pdf(&sc, prim, shape, P.prev_p, p, n)),
                   weigh);
      P.L = v3_select(P.L, v3_add(P.L, v3_scale(v3_mul(P.beta, le), w)), seen);
    }
    if (max_depth >= 0) live &= ~STRATA_MASK(P.depth + 1 >= max_depth);

    const STRATA_ILANE mi = STRATA_AS(int, strata_gather_w(shapes, 2 * shape, 3));  // the material
    const StrataV3 rho = v3_gather(materials, 2 * mi);
    const STRATA_FLANE ior = strata_gather_w(materials, 2 * mi, 3);
    const STRATA_ILANE type = STRATA_AS(int, strata_gather_w(materials, 2 * mi + 1, 0));
    const STRATA_ILANE two_sided = STRATA_AS(int, strata_gather_w(materials, 2 * mi + 1, 1));
    const STRATA_ULANE block = STRATA_RENDER_CAMERA_BLOCK + 1 +
                               STRATA_RENDER_BLOCKS_PER_VERTEX * STRATA_AS(uint, P.depth);
    const STRATA_ULANE ks = min(k, spp - 1);
    const StrataUniforms4 ub =
        strata_render_cached_uniforms(sampler, &seeds, pixel, ks, spp, block, stream, k0, k1);

    const STRATA_ILANE front = STRATA_MASK(cos_o > 0);
    const STRATA_ILANE glass = STRATA_MASK(type == STRATA_MATERIAL_DIELECTRIC);
    // The back of a one-sided surface is black.
    live &= glass | front | STRATA_MASK(two_sided != 0);
    const StrataV3 ns = v3_select(v3_neg(n), n, front);  // the normal on wo's side
    const STRATA_FLANE cos_i = fabs(cos_o);
    // Mirrors, and the reflections of glass: about ns.
    StrataV3 wi = v3_madd(v3_neg(wo), 2 * cos_i, ns);
    StrataV3 beta = P.beta;
    const STRATA_ILANE mirror = STRATA_MASK(type == STRATA_MATERIAL_MIRROR);
    beta = v3_select(beta, v3_mul(beta, rho), mirror);
    STRATA_FLANE eta_scale = P.eta_scale;
    if (STRATA_ANY(live & glass)) {
      // Fresnel reflectance of a smooth dielectric, eta = n_t / n_i; 1 on
      // total internal reflection.
      const STRATA_FLANE eta = select(1 / ior, ior, front);
      const STRATA_FLANE sin2_t = (1 - cos_i * cos_i) / (eta * eta);
      const STRATA_ILANE tir = STRATA_MASK(sin2_t >= 1);
      const STRATA_FLANE cos_t = sqrt(fmax(0.0f, 1 - sin2_t));
      const STRATA_FLANE rs = (cos_i - eta * cos_t) / (cos_i + eta * cos_t);
      const STRATA_FLANE rp = (eta * cos_i - cos_t) / (eta * cos_i + cos_t);
      const STRATA_FLANE F = select(0.5f * (rs * rs + rp * rp), (STRATA_FLANE)1, tir);
      const STRATA_ILANE refract = glass & ~STRATA_MASK(ub.z < F);
      const StrataV3 wt = v3_normalize(v3_madd(v3_scale(wo, -1 / eta), cos_i / eta - cos_t, ns));
      wi = v3_select(wi, wt, refract);
      beta = v3_select(beta, v3_scale(beta, 1 / (eta * eta)), refract);
      eta_scale = select(eta_scale, eta_scale * (eta * eta), refract);
    }
    const STRATA_ILANE diffuse = live & ~glass & ~mirror;
    if (STRATA_ANY(diffuse)) {
      // Next-event estimation: one light sample, weighed against the
      // chance that BSDF sampling finds the same point.
      if (nee) {
        const StrataUniforms4 ul =
            strata_render_cached_uniforms(sampler, &seeds, pixel, ks, spp, block + 1, stream, k0,
                                          k1);
        const StrataLightSamples ls = strata_lanes_sample_light(&sc, p, ul.x, ul.y, ul.z);
        const StrataV3 to = v3_sub(ls.q, p);
        const STRATA_FLANE dist = v3_length(to);
        const StrataV3 dir = v3_scale(to, 1 / dist);
        const STRATA_FLANE cos_s = v3_dot(ns, dir);
        const STRATA_ILANE lit = diffuse & STRATA_MASK(cos_s > 0) & STRATA_MASK(ls.pdf > 0) &
                                 v3_any_positive(ls.le);
        const StrataV3 from = strata_lanes_offset(p, n, dir);
        const StrataV3 q = strata_lanes_offset(ls.q, ls.n, v3_neg(dir));
        const StrataV3 gap = v3_sub(q, from);
        const STRATA_FLANE len = v3_length(gap);
        const STRATA_ILANE seen_light =
            lit & ~strata_lanes_occluded(&sc, brute, from, v3_scale(gap, 1 / len),
                                         len * (1 - 1e-4f), lit);
        const STRATA_FLANE w = strata_lanes_power2(ls.pdf, cos_s * M_1_PI_F);
        const StrataV3 add =
            v3_scale(v3_mul(v3_mul(P.beta, rho), ls.le), M_1_PI_F * cos_s * w / ls.pdf);
        P.L = v3_select(P.L, v3_add(P.L, add), seen_light);
      }
      // The cosine lobe: f cos / pdf is the reflectance.
      const STRATA_FLANE r = sqrt(ub.x);
      STRATA_FLANE cphi;
      const STRATA_FLANE sphi = strata_sincos_turn(ub.y, &cphi);
      StrataV3 t, b;
      strata_lanes_frame(ns, &t, &b);
      const STRATA_FLANE cz = sqrt(fmax(0.0f, 1 - ub.x));
      const StrataV3 wd = v3_madd(v3_madd(v3_scale(ns, cz), r * cphi, t), r * sphi, b);
      wi = v3_select(wi, wd, diffuse);
      beta = v3_select(beta, v3_mul(beta, rho), diffuse);
      P.prev_pdf = select(P.prev_pdf, cz * M_1_PI_F, diffuse);
    }
    P.prev_delta = select(P.prev_delta, ~diffuse, live);
    // Russian roulette, unbiased: survivors carry 1 / q.
    const STRATA_ILANE roulette = live & STRATA_MASK(P.depth >= rr_depth);
    if (STRATA_ANY(roulette)) {
      const STRATA_FLANE q = fmin(v3_max_component(beta) * eta_scale, 0.95f);
      live &= ~(roulette & ~STRATA_MASK(ub.w < q));
      beta = v3_select(beta, v3_scale(beta, 1 / q), roulette);
    }
    live &= v3_any_positive(beta);
    P.beta = beta;
    P.eta_scale = eta_scale;
    P.prev_p = v3_select(P.prev_p, p, live);
    P.o = v3_select(P.o, strata_lanes_offset(p, n, wi), live);
    P.d = v3_select(P.d, wi, live);
    P.depth += live & (STRATA_ILANE)1;

    // The paths that ended: their radiance into their pixels, in sample order.
    const STRATA_ILANE ended = active & ~live;
    active = live;
    start = (STRATA_ILANE)0;
    if (STRATA_ANY(ended)) {
      const STRATA_ILANE finite = STRATA_MASK(isfinite(P.L.x)) & STRATA_MASK(isfinite(P.L.y)) &
                                  STRATA_MASK(isfinite(P.L.z));
      const STRATA_LLANE add = STRATA_CONVERT(long, ended & finite);
      const STRATA_LLANE bad = STRATA_CONVERT(long, ended & ~finite);
      // Welford: a merge with a one-point part.
      const STRATA_DLANE n1 = m.n + 1, inv = 1 / n1;
      const STRATA_DLANE x[4] = {STRATA_CONVERT(double, P.L.x), STRATA_CONVERT(double, P.L.y),
                                 STRATA_CONVERT(double, P.L.z),
                                 (STRATA_CONVERT(double, P.L.x) + STRATA_CONVERT(double, P.L.y) +
                                  STRATA_CONVERT(double, P.L.z)) / 3};
      for (int c = 0; c < 4; ++c) {
        const STRATA_DLANE delta = x[c] - m.mean[c];
        const STRATA_DLANE next = m.mean[c] + delta * inv;
        m.m2[c] = select(m.m2[c], m.m2[c] + delta * (x[c] - next), add);
        m.mean[c] = select(m.mean[c], next, add);
      }
      m.n = select(m.n, n1, add);
      m.nonfinite = select(m.nonfinite, m.nonfinite + 1, bad);
      k += STRATA_AS(uint, ended) & 1u;
      start = ended & STRATA_MASK(k < end) & ~strata_lanes_pixel_done(&m, target, min_spp);
    }
  }

  {
    double w[STRATA_PIXEL_WORDS][STRATA_WIDTH];
    STRATA_STORE(m.n, w[STRATA_PIXEL_N]);
    for (int c = 0; c < 4; ++c) {
      STRATA_STORE(m.mean[c], w[STRATA_PIXEL_MEAN + c]);
      STRATA_STORE(m.m2[c], w[STRATA_PIXEL_M2 + c]);
    }
    STRATA_STORE(m.nonfinite, w[STRATA_PIXEL_NONFINITE]);
    for (int l = 0; l < STRATA_WIDTH; ++l) {
      const uint i = g * STRATA_WIDTH + l;
      if (i >= pixels) break;
      __global double* s = state + (size_t)i * STRATA_PIXEL_WORDS;
      for (int j = 0; j < STRATA_PIXEL_WORDS; ++j) s[j] = w[j][l];
    }
  }
}
