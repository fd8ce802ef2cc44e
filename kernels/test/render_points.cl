// The uniforms of render/points.cl for the tests, on any lane type: lane l
// of work-item i draws counter n = i STRATA_WIDTH + l, (pixel[n], sample[n],
// block[n]), and writes its four uniforms to out[c N + n], N the number of
// counters, so the scalar and the vector builds can be compared word for
// word.
__kernel void strata_draw_render_points(__global const uint* pixel, __global const uint* sample,
                                   __global const uint* block, uint count, int sampler, uint spp,
                                   uint stream, uint k0, uint k1, __global float* out) {
  const uint n = get_global_id(0) * STRATA_WIDTH;
  const StrataUniforms4 u =
      strata_render_uniforms(sampler, STRATA_LOAD(pixel + n), STRATA_LOAD(sample + n), spp,
                             STRATA_LOAD(block + n), stream, k0, k1);
  STRATA_STORE(u.x, out + n);
  STRATA_STORE(u.y, out + count + n);
  STRATA_STORE(u.z, out + 2 * count + n);
  STRATA_STORE(u.w, out + 3 * count + n);
}
