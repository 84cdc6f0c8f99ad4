// pkddem: attributes of the vectorised gravity kernels (gravity_tree.cpp, local_expansion.cpp).
#ifndef PKDDEM_CORE_SIMD_KERNEL_H
#define PKDDEM_CORE_SIMD_KERNEL_H

// Compiled three times by GCC on x86-64 Linux: for the baseline (SSE2) and for x86-64-v3
// (AVX2 + FMA) and x86-64-v4 (AVX-512), the one picked at load time.
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#define PKDDEM_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#else
#define PKDDEM_KERNEL
#endif
#define PKDDEM_INLINE inline __attribute__((always_inline))
#define PKDDEM_PRAGMA(x) _Pragma(#x)

#endif
