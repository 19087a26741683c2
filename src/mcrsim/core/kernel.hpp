#pragma once
// MCRSIM_KERNEL marks the few hot routines built from small fixed-size Eigen products (the rod element and its
// tangent, the Newton assembly and update, the block-tridiagonal factorisation, solves and product, the proximity
// probes and the swept check).
//
// - flatten: the Eigen kernels they call are inlined into one body.
// - On x86-64 with GCC, each is also compiled twice, for x86-64-v3 (AVX2, FMA) and for the baseline, and the
//   loader picks the clone the processor supports (GNU ifunc). The build stays portable, while machines from
//   the last decade get the wider vectors.
//
// A machine always runs the same clone, so its outputs stay bit-identical from run to run. Two machines with
// different processors may differ in the last bits: FMA rounds a product and a sum once instead of twice.
//
// Defining MCRSIM_PORTABLE_KERNELS (e.g. CMAKE_CXX_FLAGS=-DMCRSIM_PORTABLE_KERNELS) builds the baseline only, to
// test that path on a machine that would pick the other.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__) && \
    !defined(MCRSIM_PORTABLE_KERNELS)
#define MCRSIM_KERNEL __attribute__((flatten, target_clones("arch=x86-64-v3", "default")))
#elif defined(__GNUC__)
#define MCRSIM_KERNEL __attribute__((flatten))
#else
#define MCRSIM_KERNEL
#endif
