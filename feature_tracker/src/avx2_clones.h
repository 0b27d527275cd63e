// Internal to feature_tracker_core: per-pixel loops compiled twice on x86-64 (GCC), AVX2 and the
// baseline (SSE2), one picked at load time. AVX2 without FMA does the same IEEE single and integer
// operations as the baseline, so both builds give identical results; 8-wide arithmetic (and
// 32-bit multiplies, which SSE2 lacks) makes them faster.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define FEATURE_TRACKER_AVX2_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define FEATURE_TRACKER_AVX2_CLONES
#endif
