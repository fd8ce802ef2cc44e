// Known-answer check of kernels/common/philox.cl on the device: one work-item per
// vector, counter in ctr[4i..4i+3], key in key[2i..2i+1].
__kernel void strata_philox_kat(__global const uint* ctr, __global const uint* key,
                                __global uint* out) {
  const size_t i = get_global_id(0);
  STRATA_ULANE c0 = ctr[4 * i], c1 = ctr[4 * i + 1], c2 = ctr[4 * i + 2], c3 = ctr[4 * i + 3];
  strata_philox4x32_10(&c0, &c1, &c2, &c3, key[2 * i], key[2 * i + 1]);
  out[4 * i] = c0;
  out[4 * i + 1] = c1;
  out[4 * i + 2] = c2;
  out[4 * i + 3] = c3;
}
