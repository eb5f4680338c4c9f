// VulkanCompute: k-means, batched gradient descent and batched DTW as compute shaders
// (kernels/*.comp, embedded as SPIR-V). Upload once, iterate on the device, read back once;
// k-means reads back one counter per Lloyd iteration. Work beyond a device's buffer or
// dispatch limits is split into chunks. Design and numbers: docs/VULKAN.md.
#include "vulkan_compute.hpp"

#include <algorithm>
#include <cmath>
#include <compare>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <stdexcept>

#include "core/error.hpp"
#include "vulkan_context.hpp"
#include "vulkan_interface.hpp"

namespace anyrig {
namespace {

using namespace vkc;

constexpr uint64_t kGroup = kWorkgroupSize;

uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

/// A cached device buffer: the chunk it serves and the binding it takes in the operation's
/// main kernel (gd, dtw, kmeans_assign). Chunk c of every operation has the keys (c, 0..3),
/// so one operation reuses (or grows) the buffers the last one left; k-means' buffers shared
/// by all its chunks have the chunk kWholeRun.
struct BufferKey {
  uint64_t chunk;
  uint32_t binding;
  auto operator<=>(const BufferKey&) const = default;
};
constexpr uint64_t kWholeRun = std::numeric_limits<uint64_t>::max();

// gd.comp and gd_wide.comp bind the same buffers at the same indices: one set of keys.
static_assert(uint32_t{kGdWideG} == kGdM && uint32_t{kGdWideB} == kGdB && uint32_t{kGdWideProblem} == kGdProblem &&
              uint32_t{kGdWideTheta} == kGdTheta);

// ---------------------------------------------------------------------------------------------
// Gradient descent: columns and chunks

/// Gradient descent's columns (problem, target) in problem order, each problem's targets padded
/// to a multiple of R with columns of target -1 (zero inputs, results dropped), split into
/// chunks of at most max_cols columns spanning at most max_probs problems.
struct GdChunk {
  size_t c0, c1, p0, p1;  ///< columns [c0, c1), problems [p0, p1]
};
struct GdPlan {
  uint64_t R = 1;
  std::vector<GdChunk> chunks;
  std::vector<uint32_t> col_problem;
  std::vector<int64_t> col_target;
};

GdPlan plan_gd(const std::vector<GramProblem>& problems, uint64_t R, uint64_t max_cols, uint64_t max_probs) {
  GdPlan plan;
  plan.R = R;
  size_t padded = 0;
  for (const auto& pr : problems) padded += ceil_div(static_cast<uint64_t>(pr.B.cols()), R) * R;
  plan.col_problem.resize(padded);
  plan.col_target.resize(padded);
  size_t col = 0;
  bool open = false;
  GdChunk cur{};
  for (size_t p = 0; p < problems.size(); ++p) {
    const size_t real = static_cast<size_t>(problems[p].B.cols());
    const size_t t = ceil_div(real, R) * R;
    size_t done = 0;
    while (done < t) {
      if (open && (cur.c1 - cur.c0 == max_cols || p - cur.p0 + 1 > max_probs)) {
        plan.chunks.push_back(cur);
        open = false;
      }
      if (!open) {
        cur = {col, col, p, p};
        open = true;
      }
      const size_t take = std::min<size_t>(t - done, max_cols - (cur.c1 - cur.c0));
      for (size_t e = 0; e < take; ++e) {
        plan.col_problem[col + e] = static_cast<uint32_t>(p);
        plan.col_target[col + e] = done + e < real ? static_cast<int64_t>(done + e) : -1;
      }
      cur.c1 += take;
      cur.p1 = p;
      col += take;
      done += take;
    }
  }
  if (open) plan.chunks.push_back(cur);
  return plan;
}

// ---------------------------------------------------------------------------------------------
// k-means: the layout of one run

/// Point chunks within the buffer limit and the partial sums each writes (a partial holds the
/// sums and count of every cluster: `slots` = k*(d+1) floats).
struct KMeansPlan {
  bool fused = false;
  uint64_t d = 0;             ///< columns on the device (fused: d padded to a multiple of 4)
  uint64_t slots = 0;         ///< k * (d + 1)
  uint64_t chunk_points = 0;  ///< generic reduction: points a partial
  std::vector<uint64_t> first, count, parts, part_base, groups;  ///< per chunk
  uint64_t total_parts = 0;
};

struct KMeansKernels {
  Kernel* update = nullptr;
  Kernel* assign = nullptr;         ///< with sums
  Kernel* assign_labels = nullptr;  ///< labels only (fused: the ACC = 0 variant)
  Kernel* reduce = nullptr;         ///< generic path only
};

struct KMeansBuffers {
  Buffer* centroids = nullptr;
  Buffer* partials = nullptr;
  Buffer* changed = nullptr;
  std::vector<Buffer*> points, labels;  ///< per chunk
};

struct KMeansRun {
  uint64_t k = 0;
  KMeansPlan plan;
  KMeansKernels kernels;
  KMeansBuffers buffers;
};

// ---------------------------------------------------------------------------------------------

class VulkanComputeImpl final : public VulkanCompute {
 public:
  VulkanComputeImpl(int device, const VulkanOptions& options) : opt_(options), ctx_(device) {
    const auto& lim = ctx_.properties().limits;
    max_bytes_ = lim.maxStorageBufferRange;
    if (opt_.max_buffer_bytes > 0) max_bytes_ = std::min<uint64_t>(max_bytes_, opt_.max_buffer_bytes);
    max_bytes_ = max_bytes_ / 16 * 16;
    max_groups_ = lim.maxComputeWorkGroupCount[0];
    if (opt_.max_groups > 0) max_groups_ = std::min(max_groups_, opt_.max_groups);
    max_groups_y_ = lim.maxComputeWorkGroupCount[1];
  }

  std::string name() const override { return "vulkan: " + ctx_.device_name(); }
  std::string device_type() const override { return device_type_name(ctx_.device_info().type); }
  std::optional<double> last_device_ms() const override { return last_ms_; }
  bool validation_enabled() const override { return ctx_.validation_enabled(); }
  std::string pipeline_cache_path() const override { return ctx_.pipeline_cache_path(); }
  void provoke_validation_error() override {
    ctx_.provoke_validation_error();
    ctx_.check_messages("vulkan provoke_validation_error");
  }

  KMeansResult kmeans(const RowMatrix& points, const RowMatrix& init, int max_iterations) override {
    check_kmeans_arguments(points, init, max_iterations);
    return guarded("kmeans", [&] { return kmeans_impl(points, init, max_iterations); });
  }

  std::vector<RowMatrix> gradient_descent(const std::vector<GramProblem>& problems,
                                          const GdParams& params) override {
    check_gd_arguments(problems, params);
    return guarded("gradient_descent", [&] { return gd_impl(problems, params); });
  }

  std::vector<double> dtw(const DtwBatch& batch) override {
    check_dtw_arguments(batch);
    return guarded("dtw", [&] { return dtw_impl(batch); });
  }

 private:
  // Every Vulkan failure becomes a BackendError naming the operation and the call (vulkan.hpp
  // puts the function's name in what()); validation messages make the operation fail too.
  template <class F>
  auto guarded(const char* op, F&& f) -> decltype(f()) {
    ctx_.take_device_ms();
    try {
      auto result = f();
      last_ms_ = ctx_.take_device_ms();
      ctx_.check_messages(std::string("vulkan ") + op);
      return result;
    } catch (const vk::SystemError& e) {
      std::string text = std::string("vulkan ") + op + ": " + e.what();
      const auto messages = ctx_.take_messages();
      if (!messages.empty()) text += " (validation: " + messages.front() + ")";
      throw BackendError(text);
    } catch (const std::bad_alloc&) {
      throw BackendError(std::string("vulkan ") + op + ": out of host memory");
    }
  }

  /// A cached buffer: grown (re-created) when too small, reused otherwise.
  Buffer& buffer(BufferKey key, size_t bytes, bool host = false) {
    auto& b = buffers_[key];
    if (!b || b->size() < bytes) {
      b.reset();
      b = std::make_unique<Buffer>(ctx_, bytes, host);
    }
    return *b;
  }

  // ---------------------------------------------------------------------------------------------
  // Gradient descent

  std::vector<RowMatrix> gd_impl(const std::vector<GramProblem>& problems, const GdParams& params) {
    std::vector<RowMatrix> out(problems.size());
    if (problems.empty()) return out;
    const Eigen::Index n = problems[0].G.rows();
    size_t total = 0;
    for (size_t p = 0; p < problems.size(); ++p) {
      out[p].setZero(n, problems[p].B.cols());
      total += static_cast<size_t>(problems[p].B.cols());
    }
    if (n == 0 || total == 0) return out;
    const bool wide = n > 16;
    if (wide && static_cast<uint64_t>(n) * 4 > ctx_.properties().limits.maxComputeSharedMemorySize)
      throw BackendError("vulkan gradient_descent: n = " + std::to_string(n) +
                         " coefficients do not fit the device's shared memory");
    // gd.comp: one invocation per R targets of one problem; gd_wide.comp: one workgroup per
    // target (R = 1).
    const uint64_t R = wide ? 1 : static_cast<uint64_t>(opt_.gd_columns);
    const uint64_t nn = static_cast<uint64_t>(n) * n;
    const uint64_t max_cols = std::min<uint64_t>({max_bytes_ / (4 * n), max_bytes_ / 4 * R,
                                                  wide ? max_groups_ : uint64_t{max_groups_} * kGroup * R}) /
                              R * R;
    const uint64_t max_probs = max_bytes_ / (4 * nn);
    if (max_cols == 0 || max_probs == 0)
      throw BackendError("vulkan gradient_descent: one problem exceeds the device's buffer limit");
    const GdPlan plan = plan_gd(problems, R, max_cols, max_probs);

    const int32_t ni = static_cast<int32_t>(n);
    Kernel& k = wide ? ctx_.kernel(kGdWideKernel, {ni, static_cast<int32_t>(ceil_div(n, kGroup))})
                     : ctx_.kernel(kGdKernel, {ni, static_cast<int32_t>(R)});
    const uint32_t iterations = static_cast<uint32_t>(params.iterations);
    Batch batch(ctx_);
    for (size_t ci = 0; ci < plan.chunks.size(); ++ci) {
      const GdChunk& ch = plan.chunks[ci];
      const size_t cols = ch.c1 - ch.c0, probs = ch.p1 - ch.p0 + 1, groups = cols / R;
      Buffer& G = buffer({ci, kGdM}, probs * nn * 4);
      Buffer& B = buffer({ci, kGdB}, cols * n * 4);
      Buffer& P = buffer({ci, kGdProblem}, groups * 4);
      Buffer& T = buffer({ci, kGdTheta}, cols * n * 4);
      upload_gd_chunk(problems, plan, ch, wide, params.alpha, G, B, P);
      if (wide)
        batch.dispatch(k, {{kGdWideG, &G}, {kGdWideB, &B}, {kGdWideProblem, &P}, {kGdWideTheta, &T}},
                       GdWidePush{static_cast<uint32_t>(cols), iterations, static_cast<float>(params.alpha)},
                       static_cast<uint32_t>(cols));
      else
        batch.dispatch(k, {{kGdM, &G}, {kGdB, &B}, {kGdProblem, &P}, {kGdTheta, &T}},
                       GdPush{static_cast<uint32_t>(groups), iterations},
                       static_cast<uint32_t>(ceil_div(groups, kGroup)));
    }
    batch.submit();
    for (size_t ci = 0; ci < plan.chunks.size(); ++ci) {
      const GdChunk& ch = plan.chunks[ci];
      const size_t cols = ch.c1 - ch.c0;
      ctx_.read(buffer({ci, kGdTheta}, cols * n * 4), cols * n * 4, [&](const void* src) {
        const float* t = static_cast<const float*>(src);
        for (size_t c = 0; c < cols; ++c) {
          RowMatrix& th = out[plan.col_problem[ch.c0 + c]];
          const int64_t tt = plan.col_target[ch.c0 + c];
          if (tt < 0) continue;
          for (Eigen::Index i = 0; i < n; ++i) th(i, tt) = t[c * n + i];
        }
      });
    }
    return out;
  }

  /// One chunk's inputs: gd.comp takes M = I - alpha G and alpha B (formed in double),
  /// gd_wide.comp G and B; both the problem of each invocation.
  void upload_gd_chunk(const std::vector<GramProblem>& problems, const GdPlan& plan, const GdChunk& ch, bool wide,
                       double alpha, Buffer& G, Buffer& B, Buffer& P) {
    const Eigen::Index n = problems[0].G.rows();
    const uint64_t nn = static_cast<uint64_t>(n) * n, R = plan.R;
    const size_t cols = ch.c1 - ch.c0, probs = ch.p1 - ch.p0 + 1, groups = cols / R;
    ctx_.write(G, probs * nn * 4, [&](void* dst) {
      float* g = static_cast<float*>(dst);
      for (size_t q = 0; q < probs; ++q) {
        const double* src = problems[ch.p0 + q].G.data();  // row-major
        for (uint64_t e = 0; e < nn; ++e)
          g[q * nn + e] = static_cast<float>(wide ? src[e] : (e % (n + 1) == 0 ? 1.0 : 0.0) - alpha * src[e]);
      }
    });
    ctx_.write(B, cols * n * 4, [&](void* dst) {
      float* b = static_cast<float*>(dst);
      for (size_t c = 0; c < cols; ++c) {
        const RowMatrix& Bm = problems[plan.col_problem[ch.c0 + c]].B;
        const int64_t t = plan.col_target[ch.c0 + c];
        for (Eigen::Index i = 0; i < n; ++i)
          b[c * n + i] = t < 0 ? 0.0f : static_cast<float>(wide ? Bm(i, t) : alpha * Bm(i, t));
      }
    });
    ctx_.write(P, groups * 4, [&](void* dst) {
      uint32_t* pp = static_cast<uint32_t*>(dst);
      for (size_t v = 0; v < groups; ++v) pp[v] = plan.col_problem[ch.c0 + v * R] - static_cast<uint32_t>(ch.p0);
    });
  }

  // ---------------------------------------------------------------------------------------------
  // DTW

  std::vector<double> dtw_impl(const DtwBatch& b) {
    std::vector<double> result(static_cast<size_t>(b.pairs), 0.0);
    if (b.pairs == 0) return result;
    const uint64_t la = b.length_a, lb = b.length_b, C = b.channels;
    // Frames as vec4s (channels padded with zeros: one load a frame for C <= 4).
    const uint64_t C4 = ceil_div(C, 4), F = C4 * 4;
    // Column block: at most dtw_block columns, and at most ~512 values (W frames of b and W
    // DP cells) in registers.
    const int wmax = std::max(1, std::min<int>(opt_.dtw_block, std::max<int>(4, static_cast<int>(512 / (C + 1)))));
    const uint64_t blocks = ceil_div(lb, wmax);
    const int W = static_cast<int>(ceil_div(lb, blocks));
    // Rows a wavefront: more rows, more overlapping dependency chains (and longer code).
    const int rows = std::max(1, std::min<int>(opt_.dtw_rows, static_cast<int>(la)));
    Kernel& k = ctx_.kernel(kDtwKernel, {static_cast<int32_t>(C4), W, static_cast<int32_t>(C), rows});
    const uint64_t per_pair = std::max(la, lb) * F * 4;
    const uint64_t max_pairs = std::min<uint64_t>({max_bytes_ / per_pair, uint64_t{max_groups_} * kGroup});
    if (max_pairs == 0) throw BackendError("vulkan dtw: one pair exceeds the device's buffer limit");
    const uint64_t pairs = b.pairs;
    const uint64_t nchunks = ceil_div(pairs, max_pairs);
    auto pack = [&](const std::vector<double>& src, uint64_t p0, uint64_t np, uint64_t len, void* dst) {
      float* out = static_cast<float*>(dst);
      const double* in = src.data() + p0 * len * C;
      for (uint64_t f = 0; f < np * len; ++f) {
        for (uint64_t c = 0; c < C; ++c) out[f * F + c] = static_cast<float>(in[f * C + c]);
        for (uint64_t c = C; c < F; ++c) out[f * F + c] = 0.0f;
      }
    };
    Batch batch(ctx_);
    for (uint64_t ci = 0; ci < nchunks; ++ci) {
      const uint64_t p0 = ci * max_pairs, np = std::min(max_pairs, pairs - p0);
      Buffer& A = buffer({ci, kDtwA}, np * la * F * 4);
      Buffer& Bb = buffer({ci, kDtwB}, np * lb * F * 4);
      Buffer& E = buffer({ci, kDtwEdge}, blocks > 1 ? np * la * 4 : 16);
      Buffer& R = buffer({ci, kDtwResult}, np * 4);
      ctx_.write(A, np * la * F * 4, [&](void* dst) { pack(b.a, p0, np, la, dst); });
      ctx_.write(Bb, np * lb * F * 4, [&](void* dst) { pack(b.b, p0, np, lb, dst); });
      const DtwPush push{static_cast<uint32_t>(np), static_cast<uint32_t>(la), static_cast<uint32_t>(lb)};
      batch.dispatch(k, {{kDtwA, &A}, {kDtwB, &Bb}, {kDtwEdge, &E}, {kDtwResult, &R}}, push,
                     static_cast<uint32_t>(ceil_div(np, kGroup)));
    }
    batch.submit();
    for (uint64_t ci = 0; ci < nchunks; ++ci) {
      const uint64_t p0 = ci * max_pairs, np = std::min(max_pairs, pairs - p0);
      ctx_.read(buffer({ci, kDtwResult}, np * 4), np * 4, [&](const void* src) {
        const float* r = static_cast<const float*>(src);
        for (uint64_t p = 0; p < np; ++p) result[p0 + p] = r[p];
      });
    }
    return result;
  }

  // ---------------------------------------------------------------------------------------------
  // k-means

  KMeansResult kmeans_impl(const RowMatrix& points, const RowMatrix& init, int max_iterations) {
    const uint64_t n = points.rows(), d_in = points.cols(), k = init.rows();
    // The fused kernel loads points as vec4s: it sees d padded with zero columns to a multiple
    // of 4 (zeros change no distance and no mean), stripped again on the way back.
    // It reads the centroids from a uniform buffer: they must fit maxUniformBufferRange.
    const bool fusable = !opt_.kmeans_force_generic &&
                         k * (ceil_div(d_in, 4) * 4 + 1) <= static_cast<uint64_t>(opt_.kmeans_fused_max_slots) &&
                         k * ceil_div(d_in, 4) * 16 <= ctx_.properties().limits.maxUniformBufferRange;
    KMeansRun run;
    run.k = k;
    std::optional<KMeansPlan> plan;
    if (fusable) plan = plan_kmeans(n, d_in, k, true);
    if (!plan) plan = plan_kmeans(n, d_in, k, false);  // the fused kernel's partials do not fit
    if (!plan) throw BackendError("vulkan kmeans: the partial sums exceed the device's buffer limit");
    run.plan = std::move(*plan);
    run.kernels = kmeans_kernels(run.plan, k);
    run.buffers = upload_kmeans(points, init, run.plan);

    KMeansResult r;
    r.labels.assign(n, -1);
    run_lloyd(run, max_iterations, r);
    read_kmeans(run, d_in, r);
    return r;
  }

  /// The run's chunks and partials with the fused or the generic kernels; nullopt where the
  /// partials do not fit the buffer limit (generic: even at one partial a chunk).
  std::optional<KMeansPlan> plan_kmeans(uint64_t n, uint64_t d_in, uint64_t k, bool fused) const {
    KMeansPlan p;
    p.fused = fused;
    p.d = fused ? ceil_div(d_in, 4) * 4 : d_in;
    p.slots = k * (p.d + 1);
    if (k * p.d * 4 > max_bytes_ || p.slots * 4 > max_bytes_)
      throw BackendError("vulkan kmeans: k x d centroids exceed the device's buffer limit");
    const uint64_t max_pts = std::max<uint64_t>(1, max_bytes_ / (p.d * 4));
    const uint64_t nchunks = ceil_div(n, max_pts);
    for (auto* v : {&p.first, &p.count, &p.parts, &p.part_base, &p.groups}) v->resize(nchunks);
    for (uint64_t c = 0; c < nchunks; ++c) {
      p.first[c] = c * max_pts;
      p.count[c] = std::min(max_pts, n - p.first[c]);
    }
    // Fused: groups of kGroup invocations, each partial one invocation's points (at least
    // kmeans_points_per_invocation of them where there are enough: few partials to add);
    // generic: chunk_points a partial, doubled until the partials fit.
    const uint64_t per_invocation = static_cast<uint64_t>(opt_.kmeans_points_per_invocation);
    for (p.chunk_points = 4096;; p.chunk_points *= 2) {
      p.total_parts = 0;
      uint64_t most_parts = 0;
      for (uint64_t c = 0; c < nchunks; ++c) {
        p.groups[c] = fused ? std::min<uint64_t>({ceil_div(p.count[c], per_invocation * kGroup), 4096, max_groups_}) : 0;
        p.parts[c] = fused ? p.groups[c] * kGroup : ceil_div(p.count[c], p.chunk_points);
        p.part_base[c] = p.total_parts;
        p.total_parts += p.parts[c];
        most_parts = std::max(most_parts, p.parts[c]);
      }
      if (p.total_parts * p.slots * 4 <= max_bytes_ && (fused || most_parts <= max_groups_y_)) return p;
      if (fused || p.chunk_points >= max_pts) return std::nullopt;  // more points a partial change nothing
    }
  }

  KMeansKernels kmeans_kernels(const KMeansPlan& p, uint64_t k) {
    const int32_t K = static_cast<int32_t>(k), D = static_cast<int32_t>(p.d);
    KMeansKernels ks;
    ks.update = &ctx_.kernel(kKMeansUpdateKernel, {K, D});
    if (p.fused) {
      // ACC (specialization constant 2): 2 adds each point by index, 1 by a one-hot pass, 0
      // writes labels only (the last assignment of a run, whose sums nobody reads).
      const int32_t accumulate = static_cast<int64_t>(p.slots) > opt_.kmeans_indexed_above_slots ? 2 : 1;
      const int32_t P = opt_.kmeans_points_per_trip;
      ks.assign = &ctx_.kernel(kKMeansAssignKernel, {K, D, accumulate, P});
      ks.assign_labels = &ctx_.kernel(kKMeansAssignKernel, {K, D, 0, P});
    } else {
      // The generic path's last assignment skips the reduction instead.
      ks.assign = ks.assign_labels = &ctx_.kernel(kKMeansGenericKernel, {K, D});
      ks.reduce = &ctx_.kernel(kKMeansReduceKernel, {K, D});
    }
    return ks;
  }

  /// The run's buffers, with the points (as floats, padded to p.d columns) and the initial
  /// centroids written.
  KMeansBuffers upload_kmeans(const RowMatrix& points, const RowMatrix& init, const KMeansPlan& p) {
    const uint64_t k = init.rows(), d_in = points.cols(), d = p.d, nchunks = p.count.size();
    KMeansBuffers b;
    b.centroids = &buffer({kWholeRun, kAssignCentroids}, k * d * 4);
    b.partials = &buffer({kWholeRun, kAssignPartials}, std::max<uint64_t>(p.total_parts, 1) * p.slots * 4);
    b.changed = &buffer({kWholeRun, kAssignChanged}, 16, true);
    b.points.resize(nchunks);
    b.labels.resize(nchunks);
    for (uint64_t c = 0; c < nchunks; ++c) {
      b.points[c] = &buffer({c, kAssignPoints}, p.count[c] * d * 4);
      b.labels[c] = &buffer({c, kAssignLabels}, p.count[c] * 4);
      ctx_.write(*b.points[c], p.count[c] * d * 4, [&](void* dst) {
        float* x = static_cast<float*>(dst);
        const double* src = points.data() + p.first[c] * d_in;
        for (uint64_t i = 0; i < p.count[c]; ++i) {
          for (uint64_t j = 0; j < d_in; ++j) x[i * d + j] = static_cast<float>(src[i * d_in + j]);
          for (uint64_t j = d_in; j < d; ++j) x[i * d + j] = 0.0f;
        }
      });
    }
    ctx_.write(*b.centroids, k * d * 4, [&](void* dst) {
      float* x = static_cast<float*>(dst);
      for (uint64_t c = 0; c < k; ++c) {
        for (uint64_t j = 0; j < d_in; ++j) x[c * d + j] = static_cast<float>(init(c, j));
        for (uint64_t j = d_in; j < d; ++j) x[c * d + j] = 0.0f;
      }
    });
    return b;
  }

  /// Labels (and, with sums, the partials) of every chunk.
  void record_assign(Batch& batch, const KMeansRun& run, bool sums) {
    const KMeansPlan& p = run.plan;
    const KMeansBuffers& b = run.buffers;
    for (uint64_t c = 0; c < p.count.size(); ++c) {
      if (p.count[c] == 0) continue;
      const uint32_t count = static_cast<uint32_t>(p.count[c]);
      if (p.fused) {
        batch.dispatch(sums ? *run.kernels.assign : *run.kernels.assign_labels,
                       {{kAssignPoints, b.points[c]},
                        {kAssignLabels, b.labels[c]},
                        {kAssignCentroids, b.centroids},
                        {kAssignPartials, b.partials},
                        {kAssignChanged, b.changed}},
                       KMeansAssignPush{count, static_cast<uint32_t>(p.part_base[c])},
                       static_cast<uint32_t>(p.groups[c]));
      } else {
        batch.dispatch(*run.kernels.assign,
                       {{kGenericPoints, b.points[c]},
                        {kGenericLabels, b.labels[c]},
                        {kGenericCentroids, b.centroids},
                        {kGenericChanged, b.changed}},
                       KMeansGenericPush{count},
                       static_cast<uint32_t>(std::min<uint64_t>({ceil_div(p.count[c], kGroup), 4096, max_groups_})));
      }
    }
    if (p.fused || !sums) return;
    batch.barrier();
    for (uint64_t c = 0; c < p.count.size(); ++c) {
      if (p.count[c] == 0) continue;
      batch.dispatch(*run.kernels.reduce,
                     {{kReducePoints, b.points[c]}, {kReduceLabels, b.labels[c]}, {kReducePartials, b.partials}},
                     KMeansReducePush{static_cast<uint32_t>(p.count[c]), static_cast<uint32_t>(p.part_base[c]),
                                      static_cast<uint32_t>(p.chunk_points)},
                     static_cast<uint32_t>(ceil_div(p.slots, kGroup)), static_cast<uint32_t>(p.parts[c]));
    }
  }

  /// One Lloyd iteration: the update from the partials, then an assignment.
  void record_iteration(Batch& batch, const KMeansRun& run, bool sums) {
    const KMeansBuffers& b = run.buffers;
    batch.dispatch(*run.kernels.update, {{kUpdatePartials, b.partials}, {kUpdateCentroids, b.centroids}},
                   KMeansUpdatePush{static_cast<uint32_t>(run.plan.total_parts)},
                   static_cast<uint32_t>(ceil_div(run.k * run.plan.d, kGroup)));
    batch.barrier();
    batch.fill(*b.changed, 0u);
    batch.barrier();
    record_assign(batch, run, sums);
  }

  /// The initial assignment and up to max_iterations iterations, stopping when no label
  /// changes: the first submit holds the assignment and the first iteration, every further
  /// iteration resubmits one recorded batch, and the last assignment writes labels only.
  void run_lloyd(const KMeansRun& run, int max_iterations, KMeansResult& r) {
    Batch first(ctx_);
    for (Buffer* labels : run.buffers.labels) first.fill(*labels, 0xFFFFFFFFu);
    first.barrier();
    record_assign(first, run, max_iterations > 0);
    if (max_iterations > 0) {
      first.barrier();
      record_iteration(first, run, max_iterations > 1);
    }
    first.submit();
    std::unique_ptr<Batch> again;
    for (int it = 1; it <= max_iterations; ++it) {
      if (it > 1 && it < max_iterations) {
        if (!again) {
          again = std::make_unique<Batch>(ctx_);
          record_iteration(*again, run, true);
        }
        again->submit();
      } else if (it > 1) {
        Batch last(ctx_);
        record_iteration(last, run, false);
        last.submit();
      }
      uint32_t moved = 0;
      ctx_.read(*run.buffers.changed, 4, [&](const void* src) { std::memcpy(&moved, src, 4); });
      r.iterations = it;
      if (moved == 0) {
        r.converged = true;
        break;
      }
    }
  }

  void read_kmeans(const KMeansRun& run, uint64_t d_in, KMeansResult& r) {
    const KMeansPlan& p = run.plan;
    for (uint64_t c = 0; c < p.count.size(); ++c)
      ctx_.read(*run.buffers.labels[c], p.count[c] * 4, [&](const void* src) {
        std::memcpy(r.labels.data() + p.first[c], src, p.count[c] * 4);
      });
    const uint64_t k = run.k, d = p.d;
    r.centroids.resize(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d_in));
    ctx_.read(*run.buffers.centroids, k * d * 4, [&](const void* src) {
      const float* x = static_cast<const float*>(src);
      for (uint64_t c = 0; c < k; ++c)
        for (uint64_t j = 0; j < d_in; ++j) r.centroids(c, j) = x[c * d + j];
    });
  }

  VulkanOptions opt_;
  mutable Context ctx_;
  uint64_t max_bytes_ = 0;
  uint32_t max_groups_ = 0;
  uint32_t max_groups_y_ = 0;
  double last_ms_ = 0.0;
  std::map<BufferKey, std::unique_ptr<Buffer>> buffers_;
};

void check_range(const char* field, int value, int lo, int hi) {
  if (value < lo || value > hi)
    throw std::invalid_argument(std::string("VulkanOptions::") + field + " is " + std::to_string(value) +
                                ", expected " + std::to_string(lo) +
                                (hi == std::numeric_limits<int>::max() ? " or more" : " to " + std::to_string(hi)));
}

}  // namespace

void check_vulkan_options(const VulkanOptions& o) {
  constexpr int any = std::numeric_limits<int>::max();
  check_range("dtw_block", o.dtw_block, 1, any);
  check_range("dtw_rows", o.dtw_rows, 1, any);
  check_range("gd_columns", o.gd_columns, 1, 8);
  check_range("kmeans_fused_max_slots", o.kmeans_fused_max_slots, 0, any);
  check_range("kmeans_indexed_above_slots", o.kmeans_indexed_above_slots, 0, any);
  check_range("kmeans_points_per_trip", o.kmeans_points_per_trip, 1, 8);
  check_range("kmeans_points_per_invocation", o.kmeans_points_per_invocation, 1, any);
}

std::unique_ptr<VulkanCompute> make_vulkan_compute(int device, const VulkanOptions& options) {
  check_vulkan_options(options);
  try {
    return std::make_unique<VulkanComputeImpl>(device, options);
  } catch (const vk::SystemError& e) {
    throw BackendError(std::string("vulkan: ") + e.what());
  }
}

std::unique_ptr<Compute> make_vulkan_compute(int device) { return make_vulkan_compute(device, VulkanOptions{}); }

std::vector<ComputeDevice> list_vulkan_devices() {
  std::vector<ComputeDevice> out;
  try {
    for (const auto& d : Context::list_devices())
      out.push_back({static_cast<int>(d.index), d.name, device_type_name(d.type)});
  } catch (const std::exception&) {
  }
  return out;
}

DeviceList describe_vulkan_devices() {
  DeviceList list;
  list.devices = list_vulkan_devices();
  if (list.devices.empty()) return list;
  try {
    const Context ctx(-1);
    list.automatic = static_cast<int>(ctx.device_info().index);
  } catch (const vk::SystemError& e) {
    list.why_none = std::string("vulkan: ") + e.what();
  } catch (const std::exception& e) {
    list.why_none = e.what();
  }
  return list;
}

}  // namespace anyrig
