// One ray per work-item through kernels/render/bvh.cl, for
// tests/device/bvh_test.cpp and bench/bvh_rays.cpp. Ray r is
// rays[2r] = (origin, tmax), rays[2r+1] = (direction, 0).

// index[r]: bvh_nearest's triangle or -1; hit[r] = (t, b1, b2, 0), t = tmax
// and b1 = b2 = 0 on a miss.
__kernel void strata_bvh_trace_nearest(__global const float4* nodes, __global const float4* tris,
                                       __global const float4* rays, __global int* index,
                                       __global float4* hit) {
  const size_t r = get_global_id(0);
  const float4 a = rays[2 * r], b = rays[2 * r + 1];
  float t = a.w, b1 = 0.0f, b2 = 0.0f;
  index[r] = bvh_nearest(nodes, tris, a.xyz, b.xyz, &t, &b1, &b2);
  hit[r] = (float4)(t, b1, b2, 0.0f);
}

// occluded[r]: bvh_occluded within the ray's tmax.
__kernel void strata_bvh_trace_occluded(__global const float4* nodes, __global const float4* tris,
                                        __global const float4* rays, __global int* occluded) {
  const size_t r = get_global_id(0);
  const float4 a = rays[2 * r], b = rays[2 * r + 1];
  occluded[r] = bvh_occluded(nodes, tris, a.xyz, b.xyz, a.w) ? 1 : 0;
}

// strata_bvh_trace_nearest for 16 consecutive rays per work-item, through
// bvh_nearest16.
__kernel void strata_bvh_trace_nearest16(__global const float4* nodes,
                                         __global const float4* tris,
                                         __global const float4* rays, __global int* index,
                                         __global float4* hit) {
  const size_t r0 = 16 * get_global_id(0);
  float a[7][16];
  for (int l = 0; l < 16; ++l) {
    const float4 p = rays[2 * (r0 + l)], q = rays[2 * (r0 + l) + 1];
    a[0][l] = p.x;
    a[1][l] = p.y;
    a[2][l] = p.z;
    a[3][l] = p.w;
    a[4][l] = q.x;
    a[5][l] = q.y;
    a[6][l] = q.z;
  }
  float16 t = vload16(0, a[3]), b1 = (float16)(0.0f), b2 = (float16)(0.0f);
  const int16 idx = bvh_nearest16(nodes, tris, vload16(0, a[0]), vload16(0, a[1]),
                                  vload16(0, a[2]), vload16(0, a[4]), vload16(0, a[5]),
                                  vload16(0, a[6]), &t, &b1, &b2);
  int out_i[16];
  float out[3][16];
  vstore16(idx, 0, out_i);
  vstore16(t, 0, out[0]);
  vstore16(b1, 0, out[1]);
  vstore16(b2, 0, out[2]);
  for (int l = 0; l < 16; ++l) {
    index[r0 + l] = out_i[l];
    hit[r0 + l] = (float4)(out[0][l], out[1][l], out[2][l], 0.0f);
  }
}
