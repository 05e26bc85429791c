#pragma once
// Double-precision atan2, sqrt and reciprocal for a CPU whose FPU has no double precision
// (the Cortex-M7 of the paper's board, fpv5-sp-d16). There every double operation is a libgcc
// call of tens of instructions and the C library's atan2 and sqrt are long chains of them
// (on the M7 in QEMU: atan2 about 2,960 instructions, sqrt 830, a division 580). These kernels
// work on the doubles' bits in 64-bit fixed point instead, where the M7 has single-cycle
// 32x32->64 multiplies (UMULL), and take their seeds from the single-precision FPU: atan2 351
// instructions, sqrt 181, a reciprocal 98 (firmware/README.md, KERNEL lines).
//
// Accuracy: faithful. The result is the fixed-point value (absolute error a few 1e-18, see
// each kernel) rounded once to double, so within 1 ulp of the exact value and usually the
// nearest double; not always the one the C library returns. Zeros, subnormals, infinities and
// NaN go to the C library. Portable C++: the host computes the same bits (integer arithmetic
// and single IEEE float operations, no fused multiply-add), which the tests use.
#include <cmath>
#include <cstdint>
#include <cstring>

namespace ik6r::detail::soft {

inline std::uint64_t bitsOf(double x) noexcept {
  std::uint64_t u;
  std::memcpy(&u, &x, sizeof u);
  return u;
}
inline double fromBits(std::uint64_t u) noexcept {
  double x;
  std::memcpy(&x, &u, sizeof x);
  return x;
}

constexpr std::uint64_t kSign = 0x8000000000000000ull;
constexpr std::uint64_t kMantissa = 0x000fffffffffffffull;
constexpr std::uint64_t kHidden = 0x0010000000000000ull;

// High 64 bits of the 128-bit product (four 32x32->64 multiplies).
inline std::uint64_t mulhi(std::uint64_t a, std::uint64_t b) noexcept {
  const std::uint64_t al = static_cast<std::uint32_t>(a), ah = a >> 32;
  const std::uint64_t bl = static_cast<std::uint32_t>(b), bh = b >> 32;
  const std::uint64_t ll = al * bl, lh = al * bh, hl = ah * bl, hh = ah * bh;
  const std::uint64_t mid = (ll >> 32) + static_cast<std::uint32_t>(lh) + static_cast<std::uint32_t>(hl);
  return hh + (lh >> 32) + (hl >> 32) + (mid >> 32);
}
// (a * b) >> 32 for a 64-bit a and a 32-bit b (two multiplies); the caller keeps it in range.
inline std::uint64_t mul64x32(std::uint64_t a, std::uint32_t b) noexcept {
  return (a >> 32) * b + ((static_cast<std::uint64_t>(static_cast<std::uint32_t>(a)) * b) >> 32);
}

inline int clz64(std::uint64_t x) noexcept { return __builtin_clzll(x); }  // x != 0

// m (nonzero) times 2^(e - 63) as a double, rounded to nearest even, sign bit `sign`; e must
// keep the result normal (it does for every caller here).
inline double pack(std::uint64_t m, int e, std::uint64_t sign) noexcept {
  const int lz = clz64(m);
  m <<= lz;
  e -= lz;
  std::uint64_t mant = m >> 11;  // 53 bits, the hidden one at bit 52
  const std::uint32_t rest = static_cast<std::uint32_t>(m) & 0x7ffu;
  mant += (rest > 0x400u) | ((rest == 0x400u) & static_cast<std::uint32_t>(mant));
  // The hidden bit adds one to the exponent field, and a rounding carry out of 53 bits one more.
  return fromBits(sign | ((static_cast<std::uint64_t>(e + 1022) << 52) + mant));
}

// 1/f for f = dn / 2^64 in [0.5, 1): in Q62 (2^62 / f, at most 2^63), relative error below
// 2^-58. The seed is the FPU's single-precision reciprocal (relative error below 2^-24), then
// Newton y (2 - f y), which squares the error, twice.
inline std::uint64_t reciprocalQ62(std::uint64_t dn) noexcept {
  const float df = static_cast<float>(static_cast<std::uint32_t>(dn >> 32));  // f 2^32, rounded
  const std::uint32_t y0 = static_cast<std::uint32_t>((1.0f / df) * 0x1p62f);  // (1/f) 2^30
  // Step 1 in 64x32: p = f y0 in Q62, e = 2 - p, y1 = y0 e.
  const std::uint64_t p0 = mul64x32(dn, y0);
  const std::uint64_t e0 = (1ull << 63) - p0;
  const std::uint64_t y1 = (mul64x32(e0, y0) << 2);  // (1/f) 2^62, error ~2^-48
  // Step 2 in 64x64.
  const std::uint64_t p1 = mulhi(dn, y1);     // f y1 in Q62
  const std::uint64_t e1 = (1ull << 63) - p1;  // (2 - f y1) in Q62
  return mulhi(y1, e1) << 2;
}

// ---- atan2 ---------------------------------------------------------------------------------
// Octant reduction on the bits (exact), then t = b/a in [0, 1] against a table of atan(j/64):
// atan(t) = atan(j/64) + atan(u), u = (t - j/64) / (1 + t j/64), |u| <= 1/128, where
// atan(u) = u - u^3 (1/3 - u^2/5 + u^4/7) leaves out under 2^-63. All in Q62 fixed point;
// the reduction's fractions are exact integers, and the one division is a Q62 reciprocal.
// Absolute error before the final rounding: below 4e-17.
inline constexpr std::uint64_t kAtanTable[65] = {
    0x0000000000000000ull, 0x00fffaaadddb94d6ull, 0x01ffd55bba97624bull,
    0x02ff7030861b453full, 0x03feab76e59fbd39ull, 0x04fd67c39f15675bull,
    0x05fb860980bc43a3ull, 0x06f8e7af9bc1f0dfull, 0x07f56ea6ab0bdb72ull,
    0x08f0fd7d821b9372ull, 0x09eb77746331362cull, 0x0ae4c08f1f6134f0ull,
    0x0bdcbda5e72d8113ull, 0x0cd35474b643130eull, 0x0dc86ba949305102ull,
    0x0ebbeaef902b9b39ull, 0x0fadbafc96406eb1ull, 0x109dc597d8636259ull,
    0x118bf5a30bf17826ull, 0x1278372057ef45beull, 0x1362773707ebcbcdull,
    0x144aa436c2af09a9ull, 0x1530ad9951cd49dbull, 0x1614840309cfe196ull,
    0x16f61941e4def08eull, 0x17d5604b63b3f75aull, 0x18b24d394a1b256eull,
    0x198cd5454d6b1868ull, 0x1a64eec3cc23fcb7ull, 0x1b3a911da65c6c6cull,
    0x1c0db4c94ec9ef8dull, 0x1cde53432c135097ull, 0x1dac670561bb4f69ull,
    0x1e77eb7f175a3444ull, 0x1f40dd0b541417ccull, 0x200738e783481726ull,
    0x20cafd29b6619f8bull, 0x218c28b6b687b419ull, 0x224abb37f7a551edull,
    0x2306b5117cf826e3ull, 0x23c01757bdfd67e7ull, 0x2476e3c5993cd439ull,
    0x252b1cb2611c61beull, 0x25dcc5080d9794e3ull, 0x268be0399c6f7688ull,
    0x27387239a82e336eull, 0x27e27f713d2de87bull, 0x288a0cb6f2b6ab82ull,
    0x292f1f464d3dc249ull, 0x29d1bcb76dd808a5ull, 0x2a71eaf7120c3d72ull,
    0x2b0fb03ee65f75a8ull, 0x2bab130e2d363020ull, 0x2c441a22baf71bdbull,
    0x2cdacc7247c10da4ull, 0x2d6f3124167b312cull, 0x2e014f8af08c679dull,
    0x2e912f1f751c1e0cull, 0x2f1ed77aba62bca0ull, 0x2faa50513f4126abull,
    0x3033a16e2b149990ull, 0x30bad2aed9858a2dull, 0x313febfeafe3ef55ull,
    0x31c2f5533980bb85ull, 0x3243f6a8885a308dull,
};
constexpr std::int64_t kPiQ61 = 0x6487ed5110b4611all;
constexpr std::int64_t kHalfPiQ61 = 0x3243f6a8885a308dll;

inline double atan2(double y, double x) noexcept {
  const std::uint64_t ux = bitsOf(x), uy = bitsOf(y);
  const std::uint64_t ax = ux & ~kSign, ay = uy & ~kSign;
  // Zero, subnormal, infinite or NaN: the library (never on the solver's regular path).
  if (static_cast<std::uint32_t>(ax >> 52) - 1u >= 0x7feu || static_cast<std::uint32_t>(ay >> 52) - 1u >= 0x7feu)
    return std::atan2(y, x);
  // Positive doubles order as their bits: a = max(|x|, |y|), b = min.
  const bool swap = ay > ax;
  const std::uint64_t a = swap ? ay : ax, b = swap ? ax : ay;
  const std::uint32_t shift = static_cast<std::uint32_t>(a >> 52) - static_cast<std::uint32_t>(b >> 52);
  const std::uint64_t A = ((a & kMantissa) | kHidden) << 3;  // [2^55, 2^56)
  const std::uint64_t B = shift >= 56 ? 0 : (((b & kMantissa) | kHidden) << 3) >> shift;
  // j = round(64 t) from the top 24 bits (one hardware division).
  const std::uint32_t ah = static_cast<std::uint32_t>(A >> 32), bh = static_cast<std::uint32_t>(B >> 32);
  const std::uint32_t j = ((bh << 6) + (ah >> 1)) / ah;  // 0..64
  // u = n/d with n = 64 (B - A j/64), d = 64 (A + B j/64): exact integers.
  const std::uint64_t jA = static_cast<std::uint64_t>(j) * A, jB = static_cast<std::uint64_t>(j) * B;
  const bool negative_u = jA > (B << 6);
  const std::uint64_t n = negative_u ? jA - (B << 6) : (B << 6) - jA;  // < 2^55.1
  const std::uint64_t d = (A << 6) + jB;                               // [2^61, 2^63)
  const int s = clz64(d);                                               // 1 or 2
  const std::uint64_t U = mulhi(n << s, reciprocalQ62(d << s));        // |u| 2^62, < 2^55.1
  // atan(|u|) = |u| - |u|^3 c, c = 1/3 - u^2 (1/5 - u^2/7).
  const std::uint64_t u2 = mulhi(U << 8, U << 8);                        // u^2 2^76, < 2^62.1
  const std::uint64_t q = u2 >> 12;                                      // u^2 2^64
  const std::uint64_t inner = 0x3333333333333333ull - mulhi(q, 0x2492492492492492ull);  // (1/5 - u^2/7) 2^64
  const std::uint64_t c = 0x5555555555555555ull - mulhi(q, inner);       // c 2^64
  const std::uint64_t u3 = mulhi(U << 8, u2);                             // |u|^3 2^82, < 2^61
  const std::uint64_t w = mulhi(u3, c) >> 20;                             // |u|^3 c 2^62
  const std::uint64_t atan_u = U - w;
  const std::uint64_t t = negative_u ? kAtanTable[j] - atan_u : kAtanTable[j] + atan_u;  // Q62, [0, pi/4]
  std::int64_t r = static_cast<std::int64_t>((t + 1) >> 1);  // Q61
  if (swap) r = kHalfPiQ61 - r;
  if (ux & kSign) r = kPiQ61 - r;
  // r is in [0, pi]; zero only when y/x is below 2^-62 (the result is then 0 to 1e-18).
  if (r == 0) return std::atan2(y, x);
  return pack(static_cast<std::uint64_t>(r), 2, uy & kSign);
}

// ---- sqrt ----------------------------------------------------------------------------------
// a = x 2^(2k) with x in [0.25, 1) in Q64; r = 1/sqrt(x) from the FPU's single-precision
// seed and two Newton steps r (3 - x r^2)/2; sqrt(a) = x r 2^k. Relative error below 2^-57
// before the final rounding.
inline double sqrt(double a) noexcept {
  const std::uint64_t ua = bitsOf(a);
  if (static_cast<std::uint32_t>(ua >> 52) - 1u >= 0x7feu) return std::sqrt(a);  // sign, zero, subnormal, inf, NaN
  const int e = static_cast<int>(ua >> 52) - 1023;                              // a = 1.m 2^e
  const std::uint64_t m = (ua & kMantissa) | kHidden;
  // x = 1.m 2^(e - 2k) in [0.25, 1) with k = floor(e/2) + 1.
  const int odd = e & 1;
  const std::uint64_t X = m << (10 + odd);  // Q64 of 1.m/4 (even e) or 1.m/2 (odd e)
  const int k = (e - odd) / 2 + 1;
  const float xf = static_cast<float>(static_cast<std::uint32_t>(X >> 32)) * 0x1p-32f;
  std::uint64_t r = static_cast<std::uint64_t>(static_cast<std::uint32_t>((1.0f / std::sqrt(xf)) * 0x1p30f)) << 32;  // Q62
  for (int i = 0; i < 2; ++i) {
    const std::uint64_t r2 = mulhi(r, r);      // r^2 2^60
    const std::uint64_t xr2 = mulhi(X, r2);    // x r^2 2^60
    const std::uint64_t f = (3ull << 60) - xr2;  // (3 - x r^2) 2^60
    r = mulhi(r, f) << 3;                      // r (3 - x r^2)/2 2^62
  }
  const std::uint64_t s = mulhi(X, r);  // sqrt(x) 2^62, in [2^61, 2^62)
  return pack(s, k + 1, 0);
}

// ---- reciprocal ----------------------------------------------------------------------------
inline double reciprocal(double d) noexcept {
  const std::uint64_t ud = bitsOf(d);
  const std::uint32_t ed = static_cast<std::uint32_t>(ud >> 52) & 0x7ffu;
  if (ed - 1u >= 0x7fdu) return 1.0 / d;  // zero, subnormal, inf, NaN, or a result that would be subnormal
  const std::uint64_t dn = ((ud & kMantissa) | kHidden) << 11;  // f 2^64, f in [0.5, 1): d = f 2^(ed - 1022)
  const std::uint64_t y = reciprocalQ62(dn);                     // (1/f) 2^62, in (2^62, 2^63]
  return pack(y, 1022 - static_cast<int>(ed) + 1, ud & kSign);
}

}  // namespace ik6r::detail::soft
