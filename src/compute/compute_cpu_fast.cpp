// The SIMD fast path of the CPU backend (`--backend cpu-fast`, make_cpu_fast_compute): the
// reference's k-means, gradient descent and DTW (compute_cpu.cpp, with which it shares the
// Lloyd loop and the gradient-descent blocks) with inner loops in GCC/Clang vector extensions,
// 8 doubles a vector (one AVX-512 register, two AVX2 registers elsewhere), double precision
// throughout. Its rounding depends on the instruction set the build targets: under AVX-512 it
// fuses multiply-adds and takes DTW's square root from a refined reciprocal-root estimate.
// tests/test_compute_cpu.cpp bounds its distance from the reference; docs/COMPUTE.md.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#if defined(__AVX512F__) || defined(__AVX__)
// GCC 12 warns falsely about _mm512_undefined_pd() inside the AVX-512 intrinsics it inlines.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <immintrin.h>
#pragma GCC diagnostic pop
#endif

#include "compute/compute.hpp"
#include "compute/compute_cpu.hpp"
#include "core/parallel.hpp"

namespace anyrig {
namespace {

// ---------------------------------------------------------------------------------------------
// Small SIMD vocabulary

constexpr int kLanes = 8;
typedef double v8d __attribute__((vector_size(64)));

inline v8d splat(double x) { return v8d{x, x, x, x, x, x, x, x}; }

/// a * b + c: one rounding under AVX-512; elsewhere as the compiler contracts it (fused where
/// the target has FMA).
inline v8d fma8(v8d a, v8d b, v8d c) {
#if defined(__AVX512F__)
  return (v8d)_mm512_fmadd_pd((__m512d)a, (__m512d)b, (__m512d)c);
#else
  return a * b + c;
#endif
}

inline v8d min8(v8d a, v8d b) {
#if defined(__AVX512F__)
  return (v8d)_mm512_min_pd((__m512d)a, (__m512d)b);
#else
  return a < b ? a : b;
#endif
}

inline v8d sqrt8(v8d a) {
#if defined(__AVX512F__)
  return (v8d)_mm512_sqrt_pd((__m512d)a);
#else
  v8d r;
  for (int l = 0; l < kLanes; ++l) r[l] = std::sqrt(a[l]);
  return r;
#endif
}

inline v8d load8(const double* p) {
  v8d v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

inline void store8(double* p, v8d v) { std::memcpy(p, &v, sizeof v); }

// ---------------------------------------------------------------------------------------------
// k-means

using cpu::KMeansPass;

/// Per lane: lhs < rhs ? yes : no.
inline v8d select_lt(v8d lhs, v8d rhs, v8d yes, v8d no) {
#if defined(__AVX512F__)
  const __mmask8 m = _mm512_cmp_pd_mask((__m512d)lhs, (__m512d)rhs, _CMP_LT_OQ);
  return (v8d)_mm512_mask_blend_pd(m, (__m512d)no, (__m512d)yes);
#else
  return lhs < rhs ? yes : no;
#endif
}

/// Nearest centroids of P blocks of 8 points held transposed in x[b*d + c] (lane = point):
/// squared Euclidean distance summed over c in order, strict "<" over ascending centroid
/// index, so ties go to the lowest index (and an all-NaN row to 0). Labels come back as
/// doubles, one a lane. P > 1 gives the core independent chains to overlap.
template <int D, int P>  // D > 0: fixed dimension; D == 0: runtime ps.d
inline void nearest8(const KMeansPass& ps, const v8d* x, v8d* label) {
  const int d = D > 0 ? D : ps.d;
  v8d best[P];
  for (int b = 0; b < P; ++b) {
    best[b] = splat(std::numeric_limits<double>::infinity());
    label[b] = splat(0.0);
  }
  // J centroids at a time: J independent dependency chains (the sum over c stays in order).
  constexpr int J = 4;
  int j = 0;
  for (; j + J <= ps.k; j += J) {
    const double* cj = ps.centroids + static_cast<size_t>(j) * d;
    v8d s[J][P];
    for (int u = 0; u < J; ++u)
      for (int b = 0; b < P; ++b) s[u][b] = splat(0.0);
    for (int c = 0; c < d; ++c)
      for (int u = 0; u < J; ++u) {
        const v8d cc = splat(cj[u * d + c]);
        for (int b = 0; b < P; ++b) {
          const v8d t = x[b * d + c] - cc;
          s[u][b] = fma8(t, t, s[u][b]);
        }
      }
    for (int u = 0; u < J; ++u) {
      const v8d jj = splat(static_cast<double>(j + u));
      for (int b = 0; b < P; ++b) {
        label[b] = select_lt(s[u][b], best[b], jj, label[b]);
        best[b] = min8(s[u][b], best[b]);  // s < best ? s : best
      }
    }
  }
  for (; j < ps.k; ++j) {
    const double* cj = ps.centroids + static_cast<size_t>(j) * d;
    v8d s[P];
    for (int b = 0; b < P; ++b) s[b] = splat(0.0);
    for (int c = 0; c < d; ++c) {
      const v8d cc = splat(cj[c]);
      for (int b = 0; b < P; ++b) {
        const v8d t = x[b * d + c] - cc;
        s[b] = fma8(t, t, s[b]);
      }
    }
    const v8d jj = splat(static_cast<double>(j));
    for (int b = 0; b < P; ++b) {
      label[b] = select_lt(s[b], best[b], jj, label[b]);
      best[b] = min8(s[b], best[b]);
    }
  }
}

/// Loads `m` (<= 8) consecutive points of dimension d into lanes: x[c][l] = p[l*d + c], zero
/// past m. (Scalar: AVX-512 gathers measured 1.6x slower here.)
inline void load_points_transposed(const double* p, int d, int m, v8d* x) {
  for (int c = 0; c < d; ++c) {
    x[c] = splat(0.0);
    for (int l = 0; l < m; ++l) x[c][l] = p[l * d + c];
  }
}

/// The nearest centroids of points [lo, hi), P blocks of 8 points at a time (cpu::NearestFn).
template <int D>  // D > 0: fixed dimension; D == 0: runtime ps.d
void nearest_fast_t(const KMeansPass& ps, int64_t lo, int64_t hi, int* labels) {
  constexpr int P = D > 0 && D <= 8 ? 2 : 1;
  constexpr int kBlock = P * kLanes;
  const int d = D > 0 ? D : ps.d;
  std::vector<v8d> xbuf(D > 0 ? 0 : static_cast<size_t>(d) * P);
  v8d xfixed[D > 0 ? D * P : 1];
  v8d* x = D > 0 ? xfixed : xbuf.data();
  for (int64_t i0 = lo; i0 < hi; i0 += kBlock) {
    const int m = static_cast<int>(std::min<int64_t>(kBlock, hi - i0));
    for (int b = 0; b < P; ++b)
      load_points_transposed(ps.points + (i0 + b * kLanes) * d, d, std::clamp(m - b * kLanes, 0, kLanes),
                             x + b * d);
    v8d lab[P];
    nearest8<D, P>(ps, x, lab);
    for (int l = 0; l < m; ++l) labels[i0 - lo + l] = static_cast<int>(lab[l / kLanes][l % kLanes]);
  }
}

void nearest_fast(const KMeansPass& ps, int64_t lo, int64_t hi, int* labels) {
  switch (ps.d) {
    case 2: return nearest_fast_t<2>(ps, lo, hi, labels);
    case 3: return nearest_fast_t<3>(ps, lo, hi, labels);
    case 8: return nearest_fast_t<8>(ps, lo, hi, labels);
    default: return nearest_fast_t<0>(ps, lo, hi, labels);
  }
}

// ---------------------------------------------------------------------------------------------
// Gradient descent: theta <- theta - alpha * (G theta - B), per problem, 8 targets a strip.
// A strip's theta (n x 8) stays in registers (fixed n) or L1 (any n) for all iterations.

/// Fixed n: one strip of 8 targets, theta and the residual in registers.
template <int N>
void gd_strip_fixed(const double* G, const double* Bs, double alpha, int iterations, double* out) {
  v8d th[N], negb[N];
  for (int i = 0; i < N; ++i) {
    th[i] = splat(0.0);
    negb[i] = -load8(Bs + i * kLanes);
  }
  const v8d a = splat(alpha);
  for (int it = 0; it < iterations; ++it) {
    v8d r[N];
    for (int i = 0; i < N; ++i) r[i] = negb[i];
    for (int j = 0; j < N; ++j)
      for (int i = 0; i < N; ++i) r[i] = fma8(splat(G[i * N + j]), th[j], r[i]);
    for (int i = 0; i < N; ++i) th[i] = fma8(-a, r[i], th[i]);
  }
  for (int i = 0; i < N; ++i) store8(out + i * kLanes, th[i]);
}

/// Any n: S strips side by side (S*8 targets) so that S independent FMA chains hide latency.
constexpr int kGenericStrips = 4;
void gd_block_generic(int n, const double* G, const double* Bs, double alpha, int iterations,
                      double* out) {
  constexpr int S = kGenericStrips;
  std::vector<v8d> th(static_cast<size_t>(n) * S, splat(0.0)), negb(static_cast<size_t>(n) * S),
      r(static_cast<size_t>(n) * S);
  for (size_t e = 0; e < negb.size(); ++e) negb[e] = -load8(Bs + e * kLanes);
  const v8d a = splat(alpha);
  for (int it = 0; it < iterations; ++it) {
    for (int i = 0; i < n; ++i) {
      v8d acc[S];
      for (int s = 0; s < S; ++s) acc[s] = negb[i * S + s];
      const double* gi = G + static_cast<size_t>(i) * n;
      for (int j = 0; j < n; ++j) {
        const v8d g = splat(gi[j]);
        for (int s = 0; s < S; ++s) acc[s] = fma8(g, th[j * S + s], acc[s]);
      }
      for (int s = 0; s < S; ++s) r[i * S + s] = acc[s];
    }
    for (size_t e = 0; e < th.size(); ++e) th[e] = fma8(-a, r[e], th[e]);
  }
  for (size_t e = 0; e < th.size(); ++e) store8(out + e * kLanes, th[e]);
}

using FixedStrip = void (*)(const double*, const double*, double, int, double*);

FixedStrip fixed_strip_for(int n) {
  switch (n) {
    case 1: return gd_strip_fixed<1>;
    case 2: return gd_strip_fixed<2>;
    case 3: return gd_strip_fixed<3>;
    case 4: return gd_strip_fixed<4>;
    case 5: return gd_strip_fixed<5>;
    case 6: return gd_strip_fixed<6>;
    case 7: return gd_strip_fixed<7>;
    case 8: return gd_strip_fixed<8>;
    case 9: return gd_strip_fixed<9>;
    case 10: return gd_strip_fixed<10>;
    case 11: return gd_strip_fixed<11>;
    case 12: return gd_strip_fixed<12>;
    default: return nullptr;
  }
}

/// Columns [col, col + cols) of one problem, in strips of 8 targets (zero padded): one strip
/// for a fixed n, kGenericStrips side by side otherwise (cpu::GdBlockFn).
void gd_block_fast(const GramProblem& pr, Eigen::Index col, Eigen::Index cols, RowMatrix& theta,
                   const GdParams& params) {
  const int ni = static_cast<int>(pr.G.rows());
  const FixedStrip fixed = fixed_strip_for(ni);
  const int S = fixed ? 1 : kGenericStrips;
  // B block, transposed into strips: [i][strip][lane], zero padded.
  std::vector<double> bs(static_cast<size_t>(ni) * S * kLanes, 0.0), th(bs.size());
  for (int i = 0; i < ni; ++i)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const int s = static_cast<int>(c / kLanes), l = static_cast<int>(c % kLanes);
      bs[(static_cast<size_t>(i) * S + s) * kLanes + l] = pr.B(i, col + c);
    }
  const double* G = pr.G.data();  // row-major n x n
  if (fixed)
    fixed(G, bs.data(), params.alpha, params.iterations, th.data());
  else
    gd_block_generic(ni, G, bs.data(), params.alpha, params.iterations, th.data());
  for (int i = 0; i < ni; ++i)
    for (Eigen::Index c = 0; c < cols; ++c) {
      const int s = static_cast<int>(c / kLanes), l = static_cast<int>(c % kLanes);
      theta(i, col + c) = th[(static_cast<size_t>(i) * S + s) * kLanes + l];
    }
}

std::vector<RowMatrix> gd_fast(const std::vector<GramProblem>& problems, const GdParams& params) {
  const int n = problems.empty() ? 0 : static_cast<int>(problems[0].G.rows());
  const Eigen::Index block_cols = (fixed_strip_for(n) ? 1 : kGenericStrips) * kLanes;
  return cpu::gd_blocks(problems, params, block_cols,
                        [&](const GramProblem& pr, Eigen::Index col, Eigen::Index cols, RowMatrix& theta) {
                          gd_block_fast(pr, col, cols, theta, params);
                        });
}

// ---------------------------------------------------------------------------------------------
// DTW: 8 pairs side by side in SIMD lanes (lane = pair), the DP two rows at a time, double
// precision. The local cost's square root is the expensive part: vsqrtpd runs about 3.8e9
// lanes/s a core here, so with AVX-512 it is computed from the 14-bit reciprocal square root
// estimate (vrsqrt14pd) and a fourth-order correction in double FMAs (see dtw_cost8).

// One group of 8 pairs a tile: the two rows of the DP give two independent dependency chains,
// which is enough, and a tile's b curves and DP row stay in L1.
constexpr int kDtwGroups = 1;
constexpr int kDtwTile = kDtwGroups * kLanes;  // pairs per tile

/// Transposes `valid` (<= groups*8) consecutive curves of `len` values each into lanes:
/// out[e*groups + g][l] = src[(g*8 + l)*len + e]; lanes past `valid` are zero.
/// AVX-512: 8 x 8 blocks, 8 contiguous (masked at the end) loads and 24 shuffles a block;
/// gathers measured 5x slower per element on this CPU (18% of the DTW time at 8 pairs a tile).
void transpose_lanes(const double* src, int len, int valid, int groups, v8d* out) {
#if defined(__AVX512F__)
  for (int g = 0; g < groups; ++g) {
    const int n = std::clamp(valid - g * kLanes, 0, kLanes);
    const double* base = src + static_cast<size_t>(g) * kLanes * len;
    for (int e = 0; e < len; e += kLanes) {
      const int m = std::min(kLanes, len - e);
      const __mmask8 mask = static_cast<__mmask8>((1u << m) - 1u);
      __m512d r[kLanes];
      for (int l = 0; l < kLanes; ++l)
        r[l] = l < n ? _mm512_maskz_loadu_pd(mask, base + static_cast<size_t>(l) * len + e)
                     : _mm512_setzero_pd();
      // t[2k] = even elements of rows 2k, 2k+1 interleaved; t[2k+1] = odd elements.
      __m512d t[kLanes];
      for (int k = 0; k < 4; ++k) {
        t[2 * k] = _mm512_unpacklo_pd(r[2 * k], r[2 * k + 1]);
        t[2 * k + 1] = _mm512_unpackhi_pd(r[2 * k], r[2 * k + 1]);
      }
      // u: elements {0,4} / {2,6} / {1,5} / {3,7} of rows 0-3 (u[0..3]) and 4-7 (u[4..7]).
      const __m512i lo = _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0);
      const __m512i hi = _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2);
      __m512d u[kLanes];
      for (int h = 0; h < 2; ++h) {  // rows 0-3, rows 4-7
        u[4 * h + 0] = _mm512_permutex2var_pd(t[4 * h + 0], lo, t[4 * h + 2]);  // elements 0, 4
        u[4 * h + 1] = _mm512_permutex2var_pd(t[4 * h + 0], hi, t[4 * h + 2]);  // 2, 6
        u[4 * h + 2] = _mm512_permutex2var_pd(t[4 * h + 1], lo, t[4 * h + 3]);  // 1, 5
        u[4 * h + 3] = _mm512_permutex2var_pd(t[4 * h + 1], hi, t[4 * h + 3]);  // 3, 7
      }
      const int element[4] = {0, 2, 1, 3};
      __m512d o[kLanes];
      for (int q = 0; q < 4; ++q) {
        o[element[q]] = _mm512_shuffle_f64x2(u[q], u[4 + q], 0x44);      // element e+k
        o[element[q] + 4] = _mm512_shuffle_f64x2(u[q], u[4 + q], 0xEE);  // element e+k+4
      }
      for (int k = 0; k < m; ++k) out[static_cast<size_t>(e + k) * groups + g] = (v8d)o[k];
    }
  }
#else
  for (size_t e = 0; e < static_cast<size_t>(len) * groups; ++e) out[e] = splat(0.0);
  for (int p = 0; p < valid; ++p)
    for (int e = 0; e < len; ++e)
      out[static_cast<size_t>(e) * groups + p / kLanes][p % kLanes] = src[static_cast<size_t>(p) * len + e];
#endif
}

/// sqrt(s) per lane, s >= 0, to within about 2 ulps of the correctly rounded root.
/// AVX-512: y = rsqrt14(s) (relative error |e| <= 2^-14), x = s*y, r = 1 - x*y (= 1 - s*y^2,
/// one rounding), then sqrt(s) = x * (1 - r)^(-1/2) = x * (1 + r/2 + 3r^2/8 + 5r^3/16 + ...),
/// summed to the r^3 term: the truncation is 35/128 r^4 ~ 4.4 e^4 <= 4e-17 relative, below the
/// rounding of the few FMAs. 7 cheap instructions instead of one vsqrtpd (about 8 cycles a
/// zmm here). s = 0: rsqrt14 gives +inf, clamped to 1e300 so that x = 0, r = 1 and the result
/// is exactly 0 (true rsqrt values are below 5e161 for any s > 0, so the clamp never bites
/// otherwise). Non-finite s (non-finite input) gives NaN instead of inf.
inline v8d dtw_cost8(v8d s) {
#if defined(__AVX512F__)
  v8d y = (v8d)_mm512_rsqrt14_pd((__m512d)s);
  y = min8(y, splat(1e300));
  const v8d x = s * y;
  const v8d r = (v8d)_mm512_fnmadd_pd((__m512d)x, (__m512d)y, (__m512d)splat(1.0));
  const v8d p = fma8(fma8(r, splat(5.0 / 16.0), splat(3.0 / 8.0)), r, splat(0.5));
  return fma8(x * r, p, x);
#elif defined(__AVX__)
  __m256d lo, hi;
  std::memcpy(&lo, &s, sizeof lo);
  std::memcpy(&hi, reinterpret_cast<const char*>(&s) + sizeof lo, sizeof hi);
  lo = _mm256_sqrt_pd(lo);
  hi = _mm256_sqrt_pd(hi);
  v8d out;
  std::memcpy(&out, &lo, sizeof lo);
  std::memcpy(reinterpret_cast<char*>(&out) + sizeof lo, &hi, sizeof hi);
  return out;
#else
  return sqrt8(s);
#endif
}

/// Squared distance of frame a (ch values in registers or L1) to frame b, summed in channel order.
template <int C>
inline v8d dtw_sq8(const v8d* a, const v8d* b, int ch) {
  const v8d t0 = a[0] - b[0];
  v8d s = t0 * t0;
  for (int c = 1; c < (C > 0 ? C : ch); ++c) {
    const v8d t = a[c] - b[c];
    s = fma8(t, t, s);
  }
  return s;
}

/// One DP cell: cost + min(up, diag, left).
inline v8d dtw_cell(v8d cost, v8d up, v8d diag, v8d left) {
  return cost + min8(min8(up, diag), left);
}

/// The DP of one tile of 8 pairs, written into result[first_pair ..]. One function of about 90
/// lines on purpose: the two rows' running cells (left, diag, up) stay in registers across the
/// column loop, which a split into helpers would pass through memory.
template <int C>  // C > 0: fixed channel count; C == 0: runtime `channels`
void dtw_tile(const DtwBatch& b, int first_pair, int prefetch_pair, double* result,
              std::vector<v8d>& buf) {
  static_assert(kDtwGroups == 1, "the DTW kernel takes one group of 8 pairs a tile");
  const int ch = C > 0 ? C : b.channels;
  const int la = b.length_a, lb = b.length_b;
  const int valid = std::min(kDtwTile, b.pairs - first_pair);
  // Layout: at[i*ch + c], bt[j*ch + c], row[j]; C == 0 also keeps two a frames (2*ch).
  const size_t na = static_cast<size_t>(la) * ch, nb = static_cast<size_t>(lb) * ch;
  buf.resize(na + nb + lb + (C > 0 ? 0 : 2 * static_cast<size_t>(ch)));
  v8d* at = buf.data();
  v8d* bt = at + na;
  v8d* row = bt + nb;
  transpose_lanes(b.a.data() + static_cast<size_t>(first_pair) * la * ch, la * ch, valid, 1, at);
  transpose_lanes(b.b.data() + static_cast<size_t>(first_pair) * lb * ch, lb * ch, valid, 1, bt);
  const v8d inf = splat(std::numeric_limits<double>::infinity());
  for (int j = 0; j < lb; ++j) row[j] = inf;  // D(0, j) for j >= 1

  // The next tile's curves (when given) are prefetched a slice per row pair, so that the
  // gathers of the next tile find them in cache: the DP hides the memory traffic.
  const char* pf[2] = {nullptr, nullptr};
  size_t pf_bytes[2] = {0, 0}, pf_step = 0;
  if (prefetch_pair >= 0 && prefetch_pair < b.pairs) {
    const size_t np = static_cast<size_t>(std::min(kDtwTile, b.pairs - prefetch_pair));
    pf[0] = reinterpret_cast<const char*>(b.a.data() + static_cast<size_t>(prefetch_pair) * la * ch);
    pf[1] = reinterpret_cast<const char*>(b.b.data() + static_cast<size_t>(prefetch_pair) * lb * ch);
    pf_bytes[0] = np * la * ch * sizeof(double);
    pf_bytes[1] = np * lb * ch * sizeof(double);
    pf_step = ((pf_bytes[0] + pf_bytes[1]) / la + 63) / 64 * 64;
  }
  auto prefetch_row = [&](int i) {
    if (!pf_step) return;
    for (size_t off = i * pf_step, end = off + pf_step; off < end; off += 64) {
      const int which = off < pf_bytes[0] ? 0 : 1;
      const size_t o = which == 0 ? off : off - pf_bytes[0];
      if (o < pf_bytes[which]) __builtin_prefetch(pf[which] + o, 0, 3);
    }
  };

  // Frames of a: in registers for a fixed channel count, else in the buffer's tail.
  v8d a_fixed[C > 0 ? 2 * C : 1];
  v8d* a0 = C > 0 ? a_fixed : row + lb;
  v8d* a1 = a0 + ch;

  // Rows i and i+1 together, row i+1 one column behind: step j computes D(i+1, j+1) (cell
  // (i, j) 0-based) and D(i+2, j) (cell (i+1, j-1)), which depend only on the previous steps,
  // so the two min-add chains run side by side. Every cell is computed with exactly the same
  // operations as one row at a time: the result does not depend on the interleaving.
  int i = 0;
  for (; i + 2 <= la; i += 2) {
    prefetch_row(i);
    prefetch_row(i + 1);
    for (int c = 0; c < ch; ++c) {
      a0[c] = at[static_cast<size_t>(i) * ch + c];
      a1[c] = at[static_cast<size_t>(i + 1) * ch + c];
    }
    // left0 = D(i+1, j), diag0 = D(i, j); left1 = D(i+2, j-1), diag1 = D(i+1, j-2).
    v8d diag0 = i == 0 ? splat(0.0) : inf, left0 = inf, diag1 = inf, left1 = inf;
    {  // step 0: row i, column 0 only
      const v8d up = row[0];
      left0 = dtw_cell(dtw_cost8(dtw_sq8<C>(a0, bt, ch)), up, diag0, left0);
      diag0 = up;
    }
    const v8d* bj = bt + ch;
    for (int j = 1; j < lb; ++j, bj += ch) {
      const v8d c0 = dtw_cost8(dtw_sq8<C>(a0, bj, ch));       // cell (i, j)
      const v8d c1 = dtw_cost8(dtw_sq8<C>(a1, bj - ch, ch));  // cell (i+1, j-1)
      const v8d up0 = row[j], up1 = left0;
      const v8d cur0 = dtw_cell(c0, up0, diag0, left0);
      const v8d cur1 = dtw_cell(c1, up1, diag1, left1);
      diag0 = up0;
      left0 = cur0;
      diag1 = up1;
      left1 = cur1;
      row[j - 1] = cur1;
    }
    // last step: row i+1, column lb-1
    row[lb - 1] = dtw_cell(dtw_cost8(dtw_sq8<C>(a1, bt + static_cast<size_t>(lb - 1) * ch, ch)),
                           left0, diag1, left1);
  }
  if (i < la) {  // odd length_a: the last row alone
    prefetch_row(i);
    for (int c = 0; c < ch; ++c) a0[c] = at[static_cast<size_t>(i) * ch + c];
    v8d left = inf, diag = i == 0 ? splat(0.0) : inf;
    const v8d* bj = bt;
    for (int j = 0; j < lb; ++j, bj += ch) {
      const v8d up = row[j];
      left = dtw_cell(dtw_cost8(dtw_sq8<C>(a0, bj, ch)), up, diag, left);
      diag = up;
      row[j] = left;
    }
  }
  for (int p = 0; p < valid; ++p) result[first_pair + p] = row[lb - 1][p];
}

std::vector<double> dtw_fast(const DtwBatch& b) {
  check_dtw_arguments(b);
  std::vector<double> result(static_cast<size_t>(b.pairs), 0.0);
  if (b.pairs == 0) return result;
  const int tiles = (b.pairs + kDtwTile - 1) / kDtwTile;
  const double cells = static_cast<double>(b.pairs) * b.length_a * b.length_b * b.channels;
  const int workers = cpu::workers_for(cells, 2e5);
  std::vector<std::vector<v8d>> bufs(static_cast<size_t>(std::max(1, workers)));
  // Tasks are runs of consecutive tiles, so that each tile can prefetch its successor.
  const int run = std::max(1, tiles / std::max(1, workers * 4));
  const int runs = (tiles + run - 1) / run;
  parallel_for(runs, workers, [&](int64_t r, int w) {
    const int t0 = static_cast<int>(r) * run, t1 = std::min(tiles, t0 + run);
    for (int t = t0; t < t1; ++t) {
      const int first = t * kDtwTile, next = t + 1 < t1 ? first + kDtwTile : -1;
      switch (b.channels) {
        case 1: dtw_tile<1>(b, first, next, result.data(), bufs[w]); break;
        case 3: dtw_tile<3>(b, first, next, result.data(), bufs[w]); break;
        default: dtw_tile<0>(b, first, next, result.data(), bufs[w]); break;
      }
    }
  });
  return result;
}

class CpuFast final : public Compute {
 public:
  std::string name() const override {
    return "cpu-fast: SIMD, " + std::to_string(thread_count()) + " threads";
  }
  KMeansResult kmeans(const RowMatrix& points, const RowMatrix& init, int max_iterations) override {
    return cpu::lloyd(points, init, max_iterations, nearest_fast);
  }
  std::vector<RowMatrix> gradient_descent(const std::vector<GramProblem>& problems,
                                          const GdParams& params) override {
    return gd_fast(problems, params);
  }
  std::vector<double> dtw(const DtwBatch& batch) override { return dtw_fast(batch); }
};

}  // namespace

std::unique_ptr<Compute> make_cpu_fast_compute() { return std::make_unique<CpuFast>(); }

}  // namespace anyrig
