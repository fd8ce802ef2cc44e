// Every triangle, in order: the traversal's signatures without a tree
// (nodes unused), until render/bvh.cl takes its place.
STRATA_INLINE bool strata_tri_hit(__global const float4* tris, int i, float3 o, float3 d, float* t,
                                  float* b1, float* b2) {
  // Moller and Trumbore (1997).
  const float3 e1 = tris[3 * i + 1].xyz, e2 = tris[3 * i + 2].xyz;
  const float3 pv = cross(d, e2);
  const float det = dot(e1, pv);
  if (det == 0) return false;
  const float inv = 1 / det;
  const float3 tv = o - tris[3 * i].xyz;
  const float u = dot(tv, pv) * inv;
  if (u < 0 || u > 1) return false;
  const float3 qv = cross(tv, e1);
  const float v = dot(d, qv) * inv;
  if (v < 0 || u + v > 1) return false;
  const float th = dot(e2, qv) * inv;
  if (!(th > 0 && th < *t)) return false;
  *t = th;
  *b1 = u;
  *b2 = v;
  return true;
}

STRATA_INLINE int bvh_nearest(__global const float4* nodes, __global const float4* tris, float3 o,
                              float3 d, float* t, float* b1, float* b2) {
  const uint n = as_uint(nodes[1].w);
  int hit = -1;
  for (uint i = 0; i < n; ++i)
    if (strata_tri_hit(tris, (int)i, o, d, t, b1, b2)) hit = (int)i;
  return hit;
}

STRATA_INLINE bool bvh_occluded(__global const float4* nodes, __global const float4* tris,
                                float3 o, float3 d, float tmax) {
  const uint n = as_uint(nodes[1].w);
  float b1, b2;
  for (uint i = 0; i < n; ++i)
    if (strata_tri_hit(tris, (int)i, o, d, &tmax, &b1, &b2)) return true;
  return false;
}
