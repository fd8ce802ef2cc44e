// The uniforms of render/points.cl for the tests, on any lane type: lane l
// of work-item i draws counter n = i STRATA_WIDTH + l, (pixel[n], sample[n],
// block[n]), and writes its four uniforms to out[c N + n], N the number of
// counters, so the scalar and the vector builds can be compared word for
// word. With `cached` above 0 the first `cached` blocks' seeds come from a
// seed cache of the lanes' pixels.
__kernel void strata_draw_render_points(__global const uint* pixel, __global const uint* sample,
                                        __global const uint* block, uint count, int sampler,
                                        uint spp, uint stream, uint k0, uint k1, uint cached,
                                        __global float* out) {
  const uint n = get_global_id(0) * STRATA_WIDTH;
  const STRATA_ULANE p = STRATA_LOAD(pixel + n), s = STRATA_LOAD(sample + n);
  const STRATA_ULANE b = STRATA_LOAD(block + n);
  StrataUniforms4 u;
  if (cached) {
    StrataSeedCache c;
    strata_render_fill_seeds(&c, cached, p, stream, k0, k1);
    u = strata_render_cached_uniforms(sampler, &c, p, s, spp, b, stream, k0, k1);
  } else {
    u = strata_render_uniforms(sampler, p, s, spp, b, stream, k0, k1);
  }
  STRATA_STORE(u.x, out + n);
  STRATA_STORE(u.y, out + count + n);
  STRATA_STORE(u.z, out + 2 * count + n);
  STRATA_STORE(u.w, out + 3 * count + n);
}
