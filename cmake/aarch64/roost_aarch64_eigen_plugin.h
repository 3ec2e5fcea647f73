// Eigen's MatrixBase plugin hook, named by roost_aarch64_unfused.h in the aarch64 build only,
// for its position in Eigen/Core: after the NEON packet math, before the GEBP product kernel.
//
// NEON's PacketMath.h declares EIGEN_HAS_SINGLE_INSTRUCTION_MADD unconditionally; SSE2 without
// FMA does not. The kernel then blocks rows by 3 packets on aarch64 and by 2 on x86-64, and rows
// left over in a 1-packet block accumulate even and odd k apart (GeneralBlockPanelKernel.h,
// the 1pX4 kernel), so a 10x10 product (the trajectory's segment cost) rounded row 9 one way on
// x86-64 and rows 6-7 of an 8x8 another way on aarch64. Undefining it here gives aarch64 the
// x86-64 blocking. The madd that the macro also selects is unfused either way
// (roost_aarch64_unfused.h), so only the blocking changes.
#undef EIGEN_HAS_SINGLE_INSTRUCTION_MADD
