// Three-component vectors of lanes: x, y and z each a STRATA_FLANE, one
// path per lane (common/lanes.cl), for the packet path tracer. OpenCL C has
// no operators on structs, hence the names.

typedef struct {
  STRATA_FLANE x, y, z;
} StrataV3;

STRATA_INLINE StrataV3 v3(STRATA_FLANE x, STRATA_FLANE y, STRATA_FLANE z) {
  StrataV3 r;
  r.x = x;
  r.y = y;
  r.z = z;
  return r;
}
// The same vector in every lane.
STRATA_INLINE StrataV3 v3_splat(float3 a) {
  return v3((STRATA_FLANE)a.x, (STRATA_FLANE)a.y, (STRATA_FLANE)a.z);
}
STRATA_INLINE StrataV3 v3_add(StrataV3 a, StrataV3 b) {
  return v3(a.x + b.x, a.y + b.y, a.z + b.z);
}
STRATA_INLINE StrataV3 v3_sub(StrataV3 a, StrataV3 b) {
  return v3(a.x - b.x, a.y - b.y, a.z - b.z);
}
STRATA_INLINE StrataV3 v3_neg(StrataV3 a) { return v3(-a.x, -a.y, -a.z); }
STRATA_INLINE StrataV3 v3_mul(StrataV3 a, StrataV3 b) {
  return v3(a.x * b.x, a.y * b.y, a.z * b.z);
}
STRATA_INLINE StrataV3 v3_scale(StrataV3 a, STRATA_FLANE s) {
  return v3(a.x * s, a.y * s, a.z * s);
}
// a + s b
STRATA_INLINE StrataV3 v3_madd(StrataV3 a, STRATA_FLANE s, StrataV3 b) {
  return v3(a.x + s * b.x, a.y + s * b.y, a.z + s * b.z);
}
STRATA_INLINE STRATA_FLANE v3_dot(StrataV3 a, StrataV3 b) {
  return a.x * b.x + a.y * b.y + a.z * b.z;
}
STRATA_INLINE STRATA_FLANE v3_length(StrataV3 a) { return sqrt(v3_dot(a, a)); }
STRATA_INLINE StrataV3 v3_normalize(StrataV3 a) { return v3_scale(a, rsqrt(v3_dot(a, a))); }
STRATA_INLINE STRATA_FLANE v3_max_component(StrataV3 a) { return fmax(a.x, fmax(a.y, a.z)); }
// The lanes with any component above zero.
STRATA_INLINE STRATA_ILANE v3_any_positive(StrataV3 a) {
  return STRATA_MASK(a.x > 0) | STRATA_MASK(a.y > 0) | STRATA_MASK(a.z > 0);
}
// b where m (an int lane mask of -1 / 0), else a.
STRATA_INLINE StrataV3 v3_select(StrataV3 a, StrataV3 b, STRATA_ILANE m) {
  return v3(select(a.x, b.x, m), select(a.y, b.y, m), select(a.z, b.z, m));
}
// Lane l of the result is p[4 i_l .. 4 i_l + 2]: the xyz of float4 i_l.
STRATA_INLINE StrataV3 v3_gather(__global const float4* p, STRATA_ILANE i) {
  __global const float* f = (__global const float*)p;
  const STRATA_ILANE j = 4 * i;
  return v3(STRATA_GATHER_AS(STRATA_FLANE, f, j), STRATA_GATHER_AS(STRATA_FLANE, f, j + 1),
            STRATA_GATHER_AS(STRATA_FLANE, f, j + 2));
}
// Component c (0 .. 3) of float4 i_l in lane l.
STRATA_INLINE STRATA_FLANE strata_gather_w(__global const float4* p, STRATA_ILANE i, int c) {
  __global const float* f = (__global const float*)p;
  const STRATA_ILANE j = 4 * i + c;
  return STRATA_GATHER_AS(STRATA_FLANE, f, j);
}

// sin and cos of 2 pi u for u in [0, 1], without a call: u less its
// nearest quarter (exact in float) is an angle within pi / 4, where Taylor
// polynomials of degrees 9 and 8 are within float's rounding, and the
// quarter turns the pair.
STRATA_INLINE STRATA_FLANE strata_sincos_turn(STRATA_FLANE u, STRATA_FLANE* c) {
  const STRATA_FLANE q = rint(4 * u);
  const STRATA_FLANE a = (u - 0.25f * q) * (2 * M_PI_F), a2 = a * a;
  const STRATA_FLANE s0 =
      a * (1 + a2 * (-1.0f / 6 + a2 * (1.0f / 120 + a2 * (-1.0f / 5040 + a2 * (1.0f / 362880)))));
  const STRATA_FLANE c0 =
      1 + a2 * (-0.5f + a2 * (1.0f / 24 + a2 * (-1.0f / 720 + a2 * (1.0f / 40320))));
  const STRATA_ILANE k = STRATA_CONVERT(int, q) & 3;
  const STRATA_ILANE odd = STRATA_MASK((k & 1) != 0);
  const STRATA_FLANE s1 = select(s0, c0, odd), c1 = select(c0, s0, odd);
  *c = select(c1, -c1, STRATA_MASK(k == 1) | STRATA_MASK(k == 2));
  return select(s1, -s1, STRATA_MASK(k >= 2));
}
