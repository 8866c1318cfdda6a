/* moldseg — what the processor can run (private): the vector code paths
 * (the pair searches' AVX-512 candidate tests) are picked at run time, so
 * that one build runs everywhere. */
#ifndef MOLDSEG_COMMON_CPU_H
#define MOLDSEG_COMMON_CPU_H

/* MS_CPU_X86_VECTORS: this compiler can build AVX-512 functions
 * (__attribute__((target("avx512f,avx512vl")))) for x86-64. */
#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__))
#define MS_CPU_X86_VECTORS 1
#endif

/* 1 when this processor runs AVX-512F and AVX-512VL (0 elsewhere). */
static inline int ms_cpu_has_avx512(void)
{
#ifdef MS_CPU_X86_VECTORS
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512vl");
#else
    return 0;
#endif
}

/* vec where `want` is set and the processor runs AVX-512, else plain (vec
 * is not named at all where the compiler cannot build it). */
#ifdef MS_CPU_X86_VECTORS
#define MS_CPU_PICK(want, vec, plain) ((want) && ms_cpu_has_avx512() ? (vec) : (plain))
#else
#define MS_CPU_PICK(want, vec, plain) ((void)(want), (plain))
#endif

#endif /* MOLDSEG_COMMON_CPU_H */
