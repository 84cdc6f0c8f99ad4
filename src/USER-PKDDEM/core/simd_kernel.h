// pkddem: how the vectorised gravity kernels (gravity_kernels.cpp, local_expansion.cpp) are
// built for several instruction sets: GCC's function multiversioning. Each kernel is compiled
// for the baseline (SSE2), x86-64-v3 (AVX2 + FMA) and x86-64-v4 (AVX-512), and the loader's
// resolver (an ifunc) binds the widest this CPU runs, once, when the library is loaded.
// PKDDEM_KERNEL clones one body for the three; a kernel with a body of its own for one of them
// writes each version under PKDDEM_KERNEL_VERSION, a "default" one included, and its body for
// x86-64-v3 under PKDDEM_KERNEL_HAS_V3. (The batched contact law is built another way, whole
// files per instruction set: ssdem_batch.h.)
//
// The resolver runs only the widest version this CPU has. So that the others run too, a test
// build may define PKDDEM_KERNEL_ONLY: every kernel is then built as that one version alone,
// the same attribute and body as its clone, and called directly: 1 the baseline ("default"),
// 3 x86-64-v3, 4 x86-64-v4 (pkddem_add_gravity_version in cmake/PkddemCore.cmake).
#ifndef PKDDEM_CORE_SIMD_KERNEL_H
#define PKDDEM_CORE_SIMD_KERNEL_H

#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && defined(__linux__)
#if defined(PKDDEM_KERNEL_ONLY)
#define PKDDEM_MULTIVERSION 0
#if PKDDEM_KERNEL_ONLY == 4
#define PKDDEM_KERNEL __attribute__((target("arch=x86-64-v4")))
#elif PKDDEM_KERNEL_ONLY == 3
#define PKDDEM_KERNEL __attribute__((target("arch=x86-64-v3")))
#define PKDDEM_KERNEL_HAS_V3 1
#else
#define PKDDEM_KERNEL
#endif
#else
#define PKDDEM_MULTIVERSION 1
#define PKDDEM_KERNEL __attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#define PKDDEM_KERNEL_VERSION(isa) __attribute__((target(isa)))
#define PKDDEM_KERNEL_HAS_V3 1
#endif
#else
#define PKDDEM_MULTIVERSION 0
#define PKDDEM_KERNEL
#endif
#ifndef PKDDEM_KERNEL_HAS_V3
#define PKDDEM_KERNEL_HAS_V3 0
#endif
#define PKDDEM_INLINE inline __attribute__((always_inline))
#define PKDDEM_PRAGMA(x) _Pragma(#x)

#endif
