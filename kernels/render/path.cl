// Path tracing, one work-item per pixel: the pixel's samples [first, end)
// in order, each a path from the camera through the pixel (box filter: a
// sample lands in its own pixel only), with next-event estimation of the
// area lights and BSDF sampling combined by the power heuristic, Russian
// roulette from rr_depth on, and the radiance it carries merged into the
// pixel's running moments one sample at a time (Welford's update, in
// double). Sample by sample is what makes the bits independent of how the
// samples are cut into passes.

typedef struct {
  float4 origin;   // xyz; w unused
  float4 forward;  // unit view direction
  float4 right;    // image +x, scaled by tan(fov / 2) times the aspect (smaller axis: 1)
  float4 up;       // image +y, scaled likewise
} Camera;

// max_depth: -1 unbounded; nee: 0 or 1; sampler: STRATA_SAMPLER_*.
typedef struct {
  int max_depth, rr_depth, nee, sampler;
} PathSettings;

STRATA_INLINE float strata_power2(float a, float b) {
  const float a2 = a * a;
  return a2 / (a2 + b * b);
}

STRATA_INLINE float3 strata_offset(float3 p, float3 n, float3 toward) {
  const float eps = 1e-4f * (1 + fmax(fabs(p.x), fmax(fabs(p.y), fabs(p.z))));
  return p + (dot(n, toward) > 0 ? eps : -eps) * n;
}

// Fresnel reflectance of a smooth dielectric; eta = n_t / n_i, cos_i >= 0.
// Returns 1 on total internal reflection, else sets *cos_t.
STRATA_INLINE float strata_fresnel(float cos_i, float eta, float* cos_t) {
  const float sin2_t = (1 - cos_i * cos_i) / (eta * eta);
  if (sin2_t >= 1) return 1;
  *cos_t = sqrt(1 - sin2_t);
  const float rs = (cos_i - eta * *cos_t) / (cos_i + eta * *cos_t);
  const float rp = (eta * cos_i - *cos_t) / (eta * cos_i + *cos_t);
  return 0.5f * (rs * rs + rp * rp);
}

STRATA_INLINE float3 strata_trace(const Scene* sc, Camera cam, PathSettings ps, float4 background,
                                  uint pixel, uint px, uint py, uint width, uint height,
                                  uint sample, uint spp, uint stream, uint k0, uint k1) {
  const StrataUniforms4 uc =
      strata_render_uniforms(ps.sampler, pixel, sample, spp, STRATA_RENDER_CAMERA_BLOCK, stream, k0, k1);
  const float sx = 2 * ((float)px + uc.x) / (float)width - 1;
  const float sy = 1 - 2 * ((float)py + uc.y) / (float)height;
  float3 d = normalize(cam.forward.xyz + sx * cam.right.xyz + sy * cam.up.xyz);
  float3 o = cam.origin.xyz;

  float3 L = (float3)(0), beta = (float3)(1);
  float eta_scale = 1;      // the radiance scaling of refractions, undone for roulette
  bool prev_delta = true;   // the last bounce was specular (or the camera's)
  float prev_pdf = 0;       // its BSDF sample's solid-angle density
  float3 prev_p = o;
  for (int depth = 0;; ++depth) {
    const Hit h = strata_nearest(sc, o, d, INFINITY);
    if (h.prim == STRATA_NO_HIT) {
      L += beta * background.xyz;  // not a light NEE samples: BSDF sampling alone
      break;
    }
    const float3 p = o + h.t * d;
    const int shape = strata_hit_shape(sc, h.prim);
    const float3 n = strata_hit_normal(sc, h.prim, p, shape);
    const float3 wo = -d;
    const float cos_o = dot(n, wo);
    const float4 sh = sc->shapes[2 * shape];
    if (cos_o > 0 && (sh.x > 0 || sh.y > 0 || sh.z > 0)) {
      float w = 1;
      if (!prev_delta && ps.nee)
        w = strata_power2(prev_pdf, strata_light_pdf(sc, h.prim, shape, prev_p, p, n));
      L += beta * sh.xyz * w;
    }
    if (ps.max_depth >= 0 && depth + 1 >= ps.max_depth) break;

    const int m = as_int(sh.w);
    const float4 mat = sc->materials[2 * m];
    const int type = as_int(sc->materials[2 * m + 1].x);
    const bool two_sided = as_int(sc->materials[2 * m + 1].y) != 0;
    const uint block = STRATA_RENDER_CAMERA_BLOCK + 1 + STRATA_RENDER_BLOCKS_PER_VERTEX * depth;
    const StrataUniforms4 ub =
        strata_render_uniforms(ps.sampler, pixel, sample, spp, block, stream, k0, k1);
    float3 wi;
    float3 ns = n;  // the normal on wo's side
    if (type == STRATA_MATERIAL_DIELECTRIC) {
      const bool entering = cos_o > 0;
      const float eta = entering ? mat.w : 1 / mat.w;
      if (!entering) ns = -n;
      const float cos_i = fabs(cos_o);
      float cos_t = 0;
      const float F = strata_fresnel(cos_i, eta, &cos_t);
      if (ub.z < F) {
        wi = 2 * cos_i * ns - wo;
      } else {
        wi = normalize(-wo / eta + (cos_i / eta - cos_t) * ns);
        beta /= eta * eta;
        eta_scale *= eta * eta;
      }
      prev_delta = true;
    } else {
      if (cos_o <= 0) {
        if (!two_sided) break;  // the back of a one-sided surface is black
        ns = -n;
      }
      if (type == STRATA_MATERIAL_MIRROR) {
        wi = 2 * fabs(cos_o) * ns - wo;
        beta *= mat.xyz;
        prev_delta = true;
      } else {
        // Next-event estimation: one light sample, weighed against the
        // chance that BSDF sampling finds the same point.
        if (ps.nee && sc->nlights > 0) {
          const StrataUniforms4 ul =
              strata_render_uniforms(ps.sampler, pixel, sample, spp, block + 1, stream, k0, k1);
          const LightSample ls = strata_sample_light(sc, p, (float4)(ul.x, ul.y, ul.z, 0));
          const float3 to = ls.q - p;
          const float dist = length(to);
          const float3 dir = to / dist;
          const float cos_s = dot(ns, dir);
          if (cos_s > 0 && ls.pdf > 0 && (ls.le.x > 0 || ls.le.y > 0 || ls.le.z > 0)) {
            const float3 from = strata_offset(p, n, dir);
            const float3 q = strata_offset(ls.q, ls.n, -dir);
            const float3 gap = q - from;
            const float len = length(gap);
            if (!strata_occluded(sc, from, gap / len, len * (1 - 1e-4f))) {
              const float bsdf_pdf = cos_s * M_1_PI_F;
              const float w = strata_power2(ls.pdf, bsdf_pdf);
              L += beta * mat.xyz * (M_1_PI_F * cos_s * w / ls.pdf) * ls.le;
            }
          }
        }
        // The cosine lobe: f cos / pdf is the reflectance.
        const float r = sqrt(ub.x), phi = 2 * M_PI_F * ub.y;
        float3 t, b;
        strata_frame(ns, &t, &b);
        const float cz = sqrt(fmax(0.0f, 1 - ub.x));
        wi = r * cos(phi) * t + r * sin(phi) * b + cz * ns;
        beta *= mat.xyz;
        prev_pdf = cz * M_1_PI_F;
        prev_delta = false;
      }
    }
    // Russian roulette, unbiased: survivors carry 1 / q.
    if (depth >= ps.rr_depth) {
      const float q = fmin(fmax(beta.x, fmax(beta.y, beta.z)) * eta_scale, 0.95f);
      if (!(ub.w < q)) break;
      beta /= q;
    }
    if (!(beta.x > 0 || beta.y > 0 || beta.z > 0)) break;
    prev_p = p;
    o = strata_offset(p, n, wi);
    d = wi;
  }
  return L;
}

// Whether a pixel's samples already meet the adaptive target: after
// min_spp samples, the standard error of its radiance (the average of R, G,
// B) within target times that radiance.
STRATA_INLINE bool strata_pixel_done(double16 s, float target, uint min_spp) {
  if (target <= 0 || s.s0 + s.s9 < (double)min_spp || s.s0 < 2) return false;
  const double var_mean = s.s8 / ((s.s0 - 1) * s.s0);
  return var_mean <= (double)target * (double)target * s.s4 * s.s4;
}

__kernel void strata_render(__global const float4* tris, __global const int* tri_shape, uint ntris,
                            __global const float4* nodes, __global const float4* spheres,
                            uint nspheres, __global const float4* shapes,
                            __global const float4* materials, __global const float* light_cdf,
                            __global const int* light_prim, uint nlights, float4 cam_origin,
                            float4 cam_forward, float4 cam_right, float4 cam_up, int4 settings,
                            float4 background, uint width, uint height, uint first_pixel,
                            uint pixels, uint first, uint end, uint spp, uint stream, uint k0,
                            uint k1, float target, uint min_spp, __global double* state) {
  const uint i = get_global_id(0);
  if (i >= pixels) return;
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
  Camera cam;
  cam.origin = cam_origin;
  cam.forward = cam_forward;
  cam.right = cam_right;
  cam.up = cam_up;
  PathSettings ps;
  ps.max_depth = settings.x;
  ps.rr_depth = settings.y;
  ps.nee = settings.z;
  ps.sampler = settings.w;
  const uint pixel = first_pixel + i;
  const uint px = pixel % width, py = pixel / width;
  // The pixel's STRATA_PIXEL_WORDS words, in the first of a double16.
  __global double* st = state + (size_t)i * STRATA_PIXEL_WORDS;
  double16 s = (double16)(0);
  s.s01234567 = vload8(0, st);
  s.s8 = st[8];
  s.s9 = st[9];
  for (uint k = first; k < end; ++k) {
    if (strata_pixel_done(s, target, min_spp)) break;
    const float3 L = strata_trace(&sc, cam, ps, background, pixel, px, py, width, height, k, spp,
                                  stream, k0, k1);
    if (!(isfinite(L.x) && isfinite(L.y) && isfinite(L.z))) {
      s.s9 += 1;
      continue;
    }
    // Welford: a merge with a one-point part.
    const double n = s.s0 + 1;
    const double3 c = convert_double3(L);
    const double4 x = (double4)(c, (c.x + c.y + c.z) / 3);
    const double4 mean = s.s1234;
    const double4 delta = x - mean;
    const double4 next = mean + delta / n;
    s.s0 = n;
    s.s1234 = next;
    s.s5678 = s.s5678 + delta * (x - next);
  }
  vstore8(s.s01234567, 0, st);
  st[8] = s.s8;
  st[9] = s.s9;
}
