# One floating-point semantics for every target architecture: the same inputs give the same bits on the amd64
# development host and on the aarch64 ECU (docs/build.md, "Same answers on both architectures").
#
# -ffp-contract=off: GCC contracts a*b + c into one fused multiply-add by default (-ffp-contract=fast, also in
# ISO C++ mode). Baseline x86-64 has no FMA instruction, so there the flag changes nothing; aarch64 has one, and
# with contraction the gain tables, the simulator and the firmware's commands differed from amd64's (measured:
# gains by up to 52 ulp, one 0.1 deg wire step in up to 90 % of a replay's commands, the limiter's flag with it).
# Rounding after every operation, as the source is written, is the one rule both can follow.
add_compile_options(-ffp-contract=off)

# EIGEN_DONT_VECTORIZE: Eigen's packet code is written per instruction set, and the two do not round alike. Its NEON
# code multiplies-and-adds with vfmaq_f64 (one rounding) whatever -ffp-contract says, its SSE2 code multiplies, then
# adds; and the two reduce and block differently (with the fused form removed, gains still differed by up to 4 ulp,
# and the camera's least-squares fit in the plant runs Eigen's NEON matrix-product kernel, which fuses explicitly).
# Eigen's scalar code is the same C++ on every target. The price is the host's SSE2 speed-up on 4x4 products, a
# fraction of the controller step (docs/build.md has the measurement); the loop has 10 ms.
add_compile_definitions(EIGEN_DONT_VECTORIZE)
