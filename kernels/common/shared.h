// Numbers the kernels and the host must agree on, in one place: OpenCL C
// reads this text (the host puts it first in every program it assembles),
// and C++ includes it (include/strata/job.hpp, kernel_source.hpp, vegas.hpp
// and src/vegas_integrator.cpp), so neither side can drift from the other.
// Plain #defines, which both languages read alike.
#ifndef STRATA_SHARED_H
#define STRATA_SHARED_H

// Samplers: the kernel's STRATA_SAMPLER, strata::Sampler.
#define STRATA_SAMPLER_PLAIN 0
#define STRATA_SAMPLER_STRATIFIED 1
#define STRATA_SAMPLER_LATIN 2
#define STRATA_SAMPLER_SOBOL 3
#define STRATA_SAMPLER_VEGAS 4

// Domains: the kernel's STRATA_DOMAIN, strata::Domain.
#define STRATA_DOMAIN_BOX 0
#define STRATA_DOMAIN_HEMISPHERE 1
#define STRATA_DOMAIN_SPHERE 2
#define STRATA_DOMAIN_SIMPLEX 3

// Importance methods: the kernel's STRATA_IMPORTANCE,
// strata::Importance::Method.
#define STRATA_IMPORTANCE_NONE 0
#define STRATA_IMPORTANCE_COSINE 1
#define STRATA_IMPORTANCE_INVERSE_CDF 2
#define STRATA_IMPORTANCE_REJECTION 3
#define STRATA_IMPORTANCE_TABULATED 4

// Samples per work-item chunk (strata::kChunk): the unit the kernel reduces
// before the host merges, so the result bits depend on it.
#define STRATA_CHUNK 4096

// What a vegas iteration trains the map on (strata_vegas's `train`):
// nothing, the VEGAS rule, or |f J| (a tabulation pilot).
#define STRATA_TRAIN_NONE 0
#define STRATA_TRAIN_VEGAS 1
#define STRATA_TRAIN_ABS 2

// The unit of the vegas packed map's edges and widths (strata::kVegasEdgeUnit):
// 2^-31, so that one interval can span the whole axis within 32 bits.
#define STRATA_VEGAS_EDGE_UNIT 0x1p-31

// Rejection: candidates a sample may draw before it gives NaN, and the
// Philox block words of its draws past the point set's own: candidate k's
// uniforms start at STRATA_TRY_BASE + STRATA_TRY_STRIDE k, and its acceptance
// uniform is the last word of that stride (STRATA_TRY_ACCEPT).
#define STRATA_MAX_TRIES 4096
#define STRATA_TRY_BASE 0x40000000u
#define STRATA_TRY_STRIDE 1024
#define STRATA_TRY_ACCEPT 1023

// Render materials: strata::Material::Type.
#define STRATA_MATERIAL_DIFFUSE 0
#define STRATA_MATERIAL_MIRROR 1
#define STRATA_MATERIAL_DIELECTRIC 2

// A render pixel's state in the kernel's double16: finite samples, the
// running mean and M2 of R, G, B and of their average (the pixel's
// radiance, whose error adaptive sampling and the image's mean use), and
// the samples that were NaN or Inf. The host keeps the first
// STRATA_PIXEL_WORDS of them.
#define STRATA_PIXEL_N 0
#define STRATA_PIXEL_MEAN 1
#define STRATA_PIXEL_M2 5
#define STRATA_PIXEL_NONFINITE 9
#define STRATA_PIXEL_WORDS 10

// The Philox blocks of one render sample: block 0 for the camera, then two
// per path vertex (its BSDF's, its light sample's).
#define STRATA_RENDER_CAMERA_BLOCK 0
#define STRATA_RENDER_BLOCKS_PER_VERTEX 2

#endif
