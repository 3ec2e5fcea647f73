// Forced into every translation unit of the aarch64 build (cmake/aarch64-toolchain.cmake) so
// that Eigen's NEON kernels round and block like its SSE2 kernels on x86-64 (issue 22, item 4).
//
// -ffp-contract=off keeps the compiler from fusing a*b+c, but Eigen 3.4 calls the fused NEON
// intrinsics by name: pmadd() uses vfmaq_f64/vfmaq_f32 when __ARM_FEATURE_FMA is set (the
// toolchain undefines it, so pmadd takes the vmla path), and the aarch64 GEBP kernel
// (arch/NEON/GeneralBlockPanelKernel.h), which every product of more than 20 rows+depth+cols
// goes through (the 36-state covariance), calls vfmaq_n_* and vfmaq_laneq_* unconditionally.
// One fused rounding instead of two changes the last bit, and the filter's covariance diverged
// at its first update. Here each of those names becomes a multiply then an add, the two IEEE
// roundings SSE2's mulpd/addpd make. arm_neon.h is included first, so its own definitions are
// untouched and a later include of it is a no-op.
#pragma once
#if defined(__aarch64__) && defined(__cplusplus)
#include <arm_neon.h>
#define vfmaq_f64(c, a, b) vaddq_f64((c), vmulq_f64((a), (b)))
#define vfmaq_n_f64(c, a, b) vaddq_f64((c), vmulq_n_f64((a), (b)))
#define vfmaq_laneq_f64(c, a, b, lane) vaddq_f64((c), vmulq_laneq_f64((a), (b), (lane)))
#define vfmaq_f32(c, a, b) vaddq_f32((c), vmulq_f32((a), (b)))
#define vfma_f32(c, a, b) vadd_f32((c), vmul_f32((a), (b)))
#define vfmaq_n_f32(c, a, b) vaddq_f32((c), vmulq_n_f32((a), (b)))
#define vfmaq_laneq_f32(c, a, b, lane) vaddq_f32((c), vmulq_laneq_f32((a), (b), (lane)))
#define vmlaq_f64(a, b, c) vaddq_f64((a), vmulq_f64((b), (c)))
#define vmlaq_f32(a, b, c) vaddq_f32((a), vmulq_f32((b), (c)))
#define vmla_f32(a, b, c) vadd_f32((a), vmul_f32((b), (c)))
// The product kernel's row blocking: see roost_aarch64_eigen_plugin.h.
#define EIGEN_MATRIXBASE_PLUGIN <roost_aarch64_eigen_plugin.h>
#endif
