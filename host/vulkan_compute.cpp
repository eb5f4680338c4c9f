// VulkanCompute: k-means, batched gradient descent and batched DTW as compute shaders
// (kernels/*.comp, embedded as SPIR-V). Upload once, iterate on the device, read back once;
// k-means reads back one counter per Lloyd iteration. Work beyond a device's buffer or
// dispatch limits is split into chunks. Design and numbers: docs/VULKAN.md.
#include "vulkan_compute.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <stdexcept>

#include "core/error.hpp"
#include "vulkan_context.hpp"

namespace anyrig {
namespace {

using vkc::Batch;
using vkc::Buffer;
using vkc::Context;
using vkc::Kernel;

constexpr uint32_t kGroup = 64;  // local_size_x of every kernel
constexpr uint64_t kGdColumns = 3;  // targets per gd.comp invocation

uint64_t ceil_div(uint64_t a, uint64_t b) { return (a + b - 1) / b; }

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
  double last_kernel_ms() const override { return last_ms_; }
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
  Buffer& buffer(int slot, size_t bytes, bool host = false) {
    auto& b = buffers_[slot];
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
    // gd.comp: one invocation per R targets of one problem (each problem's targets padded to
    // a multiple of R with zero columns, whose results are dropped); gd_wide.comp: R = 1.
    const uint64_t R = wide ? 1 : gd_columns();
    const uint64_t nn = static_cast<uint64_t>(n) * n;
    const uint64_t max_cols = std::min<uint64_t>({max_bytes_ / (4 * n), max_bytes_ / 4 * R,
                                                  wide ? max_groups_ : uint64_t{max_groups_} * kGroup * R}) /
                              R * R;
    const uint64_t max_probs = max_bytes_ / (4 * nn);
    if (max_cols == 0 || max_probs == 0)
      throw BackendError("vulkan gradient_descent: one problem exceeds the device's buffer limit");

    // Columns (problem, target) in problem order, split into chunks within the limits; a
    // padding column has target -1.
    struct Chunk {
      size_t c0, c1, p0, p1;
    };
    std::vector<Chunk> chunks;
    size_t padded = 0;
    for (const auto& pr : problems) padded += ceil_div(static_cast<uint64_t>(pr.B.cols()), R) * R;
    std::vector<uint32_t> col_problem(padded);
    std::vector<int64_t> col_target(padded);
    {
      size_t col = 0;
      bool open = false;
      Chunk cur{};
      for (size_t p = 0; p < problems.size(); ++p) {
        const size_t real = static_cast<size_t>(problems[p].B.cols());
        const size_t t = ceil_div(real, R) * R;
        size_t done = 0;
        while (done < t) {
          if (open && (cur.c1 - cur.c0 == max_cols || p - cur.p0 + 1 > max_probs)) {
            chunks.push_back(cur);
            open = false;
          }
          if (!open) {
            cur = {col, col, p, p};
            open = true;
          }
          const size_t take = std::min<size_t>(t - done, max_cols - (cur.c1 - cur.c0));
          for (size_t e = 0; e < take; ++e) {
            col_problem[col + e] = static_cast<uint32_t>(p);
            col_target[col + e] = done + e < real ? static_cast<int64_t>(done + e) : -1;
          }
          cur.c1 += take;
          cur.p1 = p;
          col += take;
          done += take;
        }
      }
      if (open) chunks.push_back(cur);
    }

    const int ni = static_cast<int>(n);
    Kernel& k = wide ? ctx_.kernel("gd_wide", 4, 16, {ni, static_cast<int32_t>(ceil_div(n, kGroup))})
                     : ctx_.kernel("gd", 4, 12, {ni, static_cast<int32_t>(R)});
    const double alpha = params.alpha;
    Batch batch(ctx_);
    for (size_t ci = 0; ci < chunks.size(); ++ci) {
      const Chunk& ch = chunks[ci];
      const size_t cols = ch.c1 - ch.c0, probs = ch.p1 - ch.p0 + 1, groups = cols / R;
      Buffer& G = buffer(slot(ci, 0), probs * nn * 4);
      Buffer& B = buffer(slot(ci, 1), cols * n * 4);
      Buffer& P = buffer(slot(ci, 2), groups * 4);
      Buffer& T = buffer(slot(ci, 3), cols * n * 4);
      // gd.comp takes M = I - alpha G and alpha B (formed in double); gd_wide.comp G and B.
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
          const RowMatrix& Bm = problems[col_problem[ch.c0 + c]].B;
          const int64_t t = col_target[ch.c0 + c];
          for (Eigen::Index i = 0; i < n; ++i)
            b[c * n + i] = t < 0 ? 0.0f : static_cast<float>(wide ? Bm(i, t) : alpha * Bm(i, t));
        }
      });
      ctx_.write(P, groups * 4, [&](void* dst) {
        uint32_t* pp = static_cast<uint32_t*>(dst);
        for (size_t v = 0; v < groups; ++v) pp[v] = col_problem[ch.c0 + v * R] - static_cast<uint32_t>(ch.p0);
      });
      struct {
        uint32_t columns, iterations;
        float alpha;
        uint32_t first_column;
      } push{static_cast<uint32_t>(groups), static_cast<uint32_t>(params.iterations),
             static_cast<float>(params.alpha), 0u};
      batch.dispatch(k, {&G, &B, &P, &T}, &push, k.push_bytes,
                     static_cast<uint32_t>(wide ? cols : ceil_div(groups, kGroup)));
    }
    batch.submit();
    for (size_t ci = 0; ci < chunks.size(); ++ci) {
      const Chunk& ch = chunks[ci];
      const size_t cols = ch.c1 - ch.c0;
      ctx_.read(buffer(slot(ci, 3), cols * n * 4), cols * n * 4, [&](const void* src) {
        const float* t = static_cast<const float*>(src);
        for (size_t c = 0; c < cols; ++c) {
          RowMatrix& th = out[col_problem[ch.c0 + c]];
          const int64_t tt = col_target[ch.c0 + c];
          if (tt < 0) continue;
          for (Eigen::Index i = 0; i < n; ++i) th(i, tt) = t[c * n + i];
        }
      });
    }
    return out;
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
    Kernel& k = ctx_.kernel("dtw", 4, 12, {static_cast<int32_t>(C4), W, static_cast<int32_t>(C), rows});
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
      Buffer& A = buffer(slot(ci, 0), np * la * F * 4);
      Buffer& Bb = buffer(slot(ci, 1), np * lb * F * 4);
      Buffer& E = buffer(slot(ci, 2), blocks > 1 ? np * la * 4 : 16);
      Buffer& R = buffer(slot(ci, 3), np * 4);
      ctx_.write(A, np * la * F * 4, [&](void* dst) { pack(b.a, p0, np, la, dst); });
      ctx_.write(Bb, np * lb * F * 4, [&](void* dst) { pack(b.b, p0, np, lb, dst); });
      const uint32_t push[3] = {static_cast<uint32_t>(np), static_cast<uint32_t>(la), static_cast<uint32_t>(lb)};
      batch.dispatch(k, {&A, &Bb, &E, &R}, push, sizeof push, static_cast<uint32_t>(ceil_div(np, kGroup)));
    }
    batch.submit();
    for (uint64_t ci = 0; ci < nchunks; ++ci) {
      const uint64_t p0 = ci * max_pairs, np = std::min(max_pairs, pairs - p0);
      ctx_.read(buffer(slot(ci, 3), np * 4), np * 4, [&](const void* src) {
        const float* r = static_cast<const float*>(src);
        for (uint64_t p = 0; p < np; ++p) result[p0 + p] = r[p];
      });
    }
    return result;
  }

  // ---------------------------------------------------------------------------------------------
  // k-means

  KMeansResult kmeans_impl(const RowMatrix& points, const RowMatrix& init, int max_iterations,
                           bool allow_fused = true) {
    const uint64_t n = points.rows(), d_in = points.cols(), k = init.rows();
    // The fused kernel loads points as vec4s: it sees d padded with zero columns to a multiple
    // of 4 (zeros change no distance and no mean), stripped again on the way back.
    // It reads the centroids from a uniform buffer: they must fit maxUniformBufferRange.
    const bool fused = allow_fused && !opt_.kmeans_force_generic &&
                       k * (ceil_div(d_in, 4) * 4 + 1) <= static_cast<uint64_t>(opt_.kmeans_fused_max_slots) &&
                       k * ceil_div(d_in, 4) * 16 <= ctx_.properties().limits.maxUniformBufferRange;
    const uint64_t d = fused ? ceil_div(d_in, 4) * 4 : d_in;
    const uint64_t S = k * (d + 1);
    if (k * d * 4 > max_bytes_ || S * 4 > max_bytes_)
      throw BackendError("vulkan kmeans: k x d centroids exceed the device's buffer limit");

    // Point chunks (buffer limits), and the partial sums each chunk writes.
    const uint64_t max_pts = std::max<uint64_t>(1, max_bytes_ / (d * 4));
    const uint64_t nchunks = ceil_div(n, max_pts);
    std::vector<uint64_t> first(nchunks), count(nchunks), parts(nchunks), part_base(nchunks), groups(nchunks);
    uint64_t chunk_points = 4096;  // generic reduction: points per partial
    uint64_t total_parts = 0;
    for (int attempt = 0; attempt < 64; ++attempt) {
      total_parts = 0;
      for (uint64_t c = 0; c < nchunks; ++c) {
        first[c] = c * max_pts;
        count[c] = std::min(max_pts, n - first[c]);
        // Fused: groups of 64 invocations, each partial one invocation's points (>= 1024 of
        // them where there are enough: few partials to add); generic: chunk_points a partial.
        groups[c] = fused ? std::min<uint64_t>({ceil_div(count[c], kmeans_per_invocation() * kGroup), 4096, max_groups_}) : 0;
        parts[c] = fused ? groups[c] * kGroup : ceil_div(count[c], chunk_points);
        part_base[c] = total_parts;
        total_parts += parts[c];
      }
      const bool fits = total_parts * S * 4 <= max_bytes_ &&
                        (fused || *std::max_element(parts.begin(), parts.end()) <= max_groups_y_);
      if (nchunks == 0 || fits) break;
      if (fused) return kmeans_impl(points, init, max_iterations, false);  // partials too big
      chunk_points *= 2;
    }

    const int32_t K = static_cast<int32_t>(k), D = static_cast<int32_t>(d);
    Kernel& update = ctx_.kernel("kmeans_update", 2, 4, {K, D});
    // The last assignment of a run (iteration max_iterations, or max_iterations = 0) needs
    // labels only: no sums (fused: the ACC = 0 variant; generic: no reduction).
    const int32_t accumulate = static_cast<int64_t>(S) > opt_.kmeans_indexed_above_slots ? 2 : 1;
    Kernel& assign = fused ? ctx_.kernel("kmeans_assign", 5, 8, {K, D, accumulate, kmeans_points()}, 1u << 2)
                           : ctx_.kernel("kmeans_assign_generic", 4, 4, {K, D});
    Kernel& assign_labels = fused ? ctx_.kernel("kmeans_assign", 5, 8, {K, D, 0, kmeans_points()}, 1u << 2) : assign;
    Kernel* reduce = fused ? nullptr : &ctx_.kernel("kmeans_reduce", 3, 12, {K, D});

    Buffer& cent = buffer(slot(0, 10), k * d * 4);
    Buffer& part = buffer(slot(0, 11), std::max<uint64_t>(total_parts, 1) * S * 4);
    Buffer& changed = buffer(slot(0, 12), 16, true);
    std::vector<Buffer*> pts(nchunks), lab(nchunks);
    for (uint64_t c = 0; c < nchunks; ++c) {
      pts[c] = &buffer(slot(c, 0), count[c] * d * 4);
      lab[c] = &buffer(slot(c, 1), count[c] * 4);
      ctx_.write(*pts[c], count[c] * d * 4, [&](void* dst) {
        float* x = static_cast<float*>(dst);
        const double* src = points.data() + first[c] * d_in;
        for (uint64_t i = 0; i < count[c]; ++i) {
          for (uint64_t j = 0; j < d_in; ++j) x[i * d + j] = static_cast<float>(src[i * d_in + j]);
          for (uint64_t j = d_in; j < d; ++j) x[i * d + j] = 0.0f;
        }
      });
    }
    ctx_.write(cent, k * d * 4, [&](void* dst) {
      float* x = static_cast<float*>(dst);
      for (uint64_t c = 0; c < k; ++c) {
        for (uint64_t j = 0; j < d_in; ++j) x[c * d + j] = static_cast<float>(init(c, j));
        for (uint64_t j = d_in; j < d; ++j) x[c * d + j] = 0.0f;
      }
    });

    auto record_assign = [&](Batch& b, bool sums) {
      for (uint64_t c = 0; c < nchunks; ++c) {
        if (count[c] == 0) continue;
        if (fused) {
          const uint32_t push[2] = {static_cast<uint32_t>(count[c]), static_cast<uint32_t>(part_base[c])};
          b.dispatch(sums ? assign : assign_labels, {pts[c], lab[c], &cent, &part, &changed}, push, sizeof push,
                     static_cast<uint32_t>(groups[c]));
        } else {
          const uint32_t push[1] = {static_cast<uint32_t>(count[c])};
          b.dispatch(assign, {pts[c], lab[c], &cent, &changed}, push, sizeof push,
                     static_cast<uint32_t>(std::min<uint64_t>({ceil_div(count[c], kGroup), 4096, max_groups_})));
        }
      }
      if (!fused && sums) {
        b.barrier();
        for (uint64_t c = 0; c < nchunks; ++c) {
          if (count[c] == 0) continue;
          const uint32_t push[3] = {static_cast<uint32_t>(count[c]), static_cast<uint32_t>(part_base[c]),
                                    static_cast<uint32_t>(chunk_points)};
          b.dispatch(*reduce, {pts[c], lab[c], &part}, push, sizeof push, static_cast<uint32_t>(ceil_div(S, kGroup)),
                     static_cast<uint32_t>(parts[c]));
        }
      }
    };
    auto record_iteration = [&](Batch& b, bool sums) {
      const uint32_t push[1] = {static_cast<uint32_t>(total_parts)};
      b.dispatch(update, {&part, &cent}, push, sizeof push, static_cast<uint32_t>(ceil_div(k * d, kGroup)));
      b.barrier();
      b.fill(changed, 0u);
      b.barrier();
      record_assign(b, sums);
    };

    KMeansResult r;
    r.labels.assign(n, -1);
    // First submit: labels = -1, the initial assignment, and (if any) the first iteration.
    Batch first_batch(ctx_);
    for (uint64_t c = 0; c < nchunks; ++c) first_batch.fill(*lab[c], 0xFFFFFFFFu);
    first_batch.barrier();
    record_assign(first_batch, max_iterations > 0);
    if (max_iterations > 0) {
      first_batch.barrier();
      record_iteration(first_batch, max_iterations > 1);
    }
    std::unique_ptr<Batch> again, last;
    if (max_iterations == 0) {
      first_batch.submit();
    } else {
      for (int it = 1; it <= max_iterations; ++it) {
        if (it == 1) {
          first_batch.submit();
        } else if (it < max_iterations) {
          if (!again) {
            again = std::make_unique<Batch>(ctx_);
            record_iteration(*again, true);
          }
          again->submit();
        } else {
          last = std::make_unique<Batch>(ctx_);
          record_iteration(*last, false);
          last->submit();
        }
        uint32_t moved = 0;
        ctx_.read(changed, 4, [&](const void* src) { std::memcpy(&moved, src, 4); });
        r.iterations = it;
        if (moved == 0) {
          r.converged = true;
          break;
        }
      }
    }
    for (uint64_t c = 0; c < nchunks; ++c)
      ctx_.read(*lab[c], count[c] * 4, [&](const void* src) {
        std::memcpy(r.labels.data() + first[c], src, count[c] * 4);
      });
    r.centroids.resize(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(d_in));
    ctx_.read(cent, k * d * 4, [&](const void* src) {
      const float* x = static_cast<const float*>(src);
      for (uint64_t c = 0; c < k; ++c)
        for (uint64_t j = 0; j < d_in; ++j) r.centroids(c, j) = x[c * d + j];
    });
    return r;
  }

  // Targets per gd.comp invocation ($ANYRIG_VK_GD_R overrides, for tuning).
  static uint64_t gd_columns() {
    static const uint64_t r = [] {
      const char* e = std::getenv("ANYRIG_VK_GD_R");
      const int v = e ? std::atoi(e) : 0;
      return static_cast<uint64_t>(v >= 1 && v <= 8 ? v : kGdColumns);
    }();
    return r;
  }

  // Points per kmeans_assign.comp loop trip ($ANYRIG_VK_KM_P overrides, for tuning).
  static int32_t kmeans_points() {
    static const int32_t p = [] {
      const int v = env_int("ANYRIG_VK_KM_P", 2);
      return v >= 1 && v <= 8 ? v : 2;
    }();
    return p;
  }

  // Points per fused-kernel invocation, i.e. per partial ($ANYRIG_VK_KM_PER overrides).
  static uint64_t kmeans_per_invocation() {
    static const uint64_t v = static_cast<uint64_t>(std::max(1, env_int("ANYRIG_VK_KM_PER", 1024)));
    return v;
  }

  static int slot(uint64_t chunk, int role) { return static_cast<int>(chunk * 16 + role); }

  VulkanOptions opt_;
  mutable Context ctx_;
  uint64_t max_bytes_ = 0;
  uint32_t max_groups_ = 0;
  uint32_t max_groups_y_ = 0;
  double last_ms_ = 0.0;
  std::map<int, std::unique_ptr<Buffer>> buffers_;
};

const char* type_name(vk::PhysicalDeviceType t) {
  switch (t) {
    case vk::PhysicalDeviceType::eDiscreteGpu: return "discrete GPU";
    case vk::PhysicalDeviceType::eIntegratedGpu: return "integrated GPU";
    case vk::PhysicalDeviceType::eVirtualGpu: return "virtual GPU";
    case vk::PhysicalDeviceType::eCpu: return "CPU";
    default: return "other";
  }
}

}  // namespace

int env_int(const char* name, int fallback) {
  const char* e = std::getenv(name);
  if (!e || !*e) return fallback;
  char* end = nullptr;
  const long v = std::strtol(e, &end, 10);
  return *end == 0 ? static_cast<int>(v) : fallback;
}

std::unique_ptr<VulkanCompute> make_vulkan_compute(int device, const VulkanOptions& options) {
  try {
    return std::make_unique<VulkanComputeImpl>(device, options);
  } catch (const vk::SystemError& e) {
    throw BackendError(std::string("vulkan: ") + e.what());
  }
}

std::unique_ptr<Compute> make_vulkan_compute(int device) { return make_vulkan_compute(device, VulkanOptions{}); }

std::vector<std::string> list_vulkan_devices() {
  std::vector<std::string> out;
  try {
    for (const auto& d : vkc::Context::list_devices())
      out.push_back(std::to_string(d.index) + ": " + d.name + " (" + type_name(d.type) + ")");
  } catch (const std::exception&) {
  }
  return out;
}

}  // namespace anyrig
