#pragma once
// The loop behind every batch rotation kernel: fixed-size views of the rows of
// a batch, a parallel for that remembers the first invalid item (the kernel
// reports it after the loop), and the validate-compute-store pattern.
#include <Eigen/Core>

#include <algorithm>
#include <cstddef>
#include <string>

#include "marionette/math/rotation_checks.h"
#include "marionette/parallel.h"
#include "marionette/math/rotation_types.h"

namespace marionette {

// Batches larger than this run on every core. Not lower: waking the other
// threads costs microseconds on an idle machine but up to a scheduler time slice
// (~10 ms, measured here) on a busy one, which only a large batch amortises.
constexpr std::ptrdiff_t rotation_parallel_threshold = 100000;

// Run item(n) for n in [0, count), in parallel when count * items_each (the
// rotations item(n) handles) is large. item returns false for invalid input and
// must not throw. Returns the first invalid n, or -1.
// Grains of ~4096 rotations: a thread that the OS preempts (other processes,
// Blender's own threads) leaves its remaining grains to the others.
template <typename F>
std::ptrdiff_t for_each_rotation(std::ptrdiff_t count, F&& item, std::ptrdiff_t items_each = 1) {
  const std::ptrdiff_t each = std::max<std::ptrdiff_t>(1, items_each);
  return parallel_first_failure(count, rotation_parallel_threshold / each + 1, item,
                                std::max<std::ptrdiff_t>(1, 4096 / each));
}

// Row n of a batch as a fixed-size Rows x Cols map (row-major; a vector when Cols == 1).
template <int Rows, int Cols = 1, typename T>
auto item(const Eigen::Ref<const RotationRows<T>>& batch, std::ptrdiff_t n) {
  using M = Eigen::Matrix<T, Rows, Cols, Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  return Eigen::Map<const M>(batch.data() + n * batch.outerStride());
}
template <int Rows, int Cols = 1, typename T>
auto item(Eigen::Ref<RotationRows<T>>& batch, std::ptrdiff_t n) {
  using M = Eigen::Matrix<T, Rows, Cols, Cols == 1 ? Eigen::ColMajor : Eigen::RowMajor>;
  return Eigen::Map<M>(batch.data() + n * batch.outerStride());
}

// Item shapes: a vector of 3 or 4 (Cols = 1) or a 3x3 matrix.
template <int Rows, int Cols = 1>
struct Shape {
  static constexpr int rows = Rows, cols = Cols, size = Rows * Cols;
};

// Call store(n, in[n]) for every item, each first checked to be a valid Kind;
// throws for the first invalid item (after the loop).
//   name  the kernel (in shape errors); what: the input (in item errors)
//   in    #N by In::size
template <RotationInput Kind, typename In, typename T, typename Store>
void for_each_valid(const char* name, const char* what, const Eigen::Ref<const RotationRows<T>>& in,
                    Store&& store) {
  require_batch_shape((std::string(name) + ": " + what).c_str(), in.rows(), in.cols(), -1, In::size);
  const auto bad = for_each_rotation(in.rows(), [&](std::ptrdiff_t n) {
    const auto x = item<In::rows, In::cols>(in, n);
    if (!valid_input<Kind>(x)) return false;
    store(n, x);
    return true;
  });
  if (bad >= 0) reject_input<Kind>(what, bad, item<In::rows, In::cols>(in, bad));
}

// Items per chunk of the kernels that run their trigonometry vectorised
// (rotation_trig.h) over a chunk at a time.
constexpr std::ptrdiff_t rotation_chunk = 128;

// for_each_valid in chunks of rotation_chunk items: each chunk gets a fresh
// Scratch (its buffers, on the stack of the thread that runs it), then
// gather(scratch, t, in[n0 + t]) for its items t = 0..m-1, then
// finish(scratch, n0, m). Throws for the first invalid item (after the loop).
template <RotationInput Kind, typename In, typename Scratch, typename T, typename Gather, typename Finish>
void for_each_valid_chunk(const char* name, const char* what, const Eigen::Ref<const RotationRows<T>>& in,
                          Gather&& gather, Finish&& finish) {
  require_batch_shape((std::string(name) + ": " + what).c_str(), in.rows(), in.cols(), -1, In::size);
  const std::ptrdiff_t count = in.rows(), chunks = (count + rotation_chunk - 1) / rotation_chunk;
  const auto bad = for_each_rotation(chunks, [&](std::ptrdiff_t chunk) {
    const std::ptrdiff_t n0 = chunk * rotation_chunk, m = std::min(rotation_chunk, count - n0);
    Scratch scratch;  // uninitialised: gather fills what finish reads
    for (std::ptrdiff_t t = 0; t < m; ++t) {
      const auto x = item<In::rows, In::cols>(in, n0 + t);
      if (!valid_input<Kind>(x)) return false;
      gather(scratch, t, x);
    }
    finish(scratch, n0, m);
    return true;
  }, rotation_chunk);
  if (bad < 0) return;
  for (std::ptrdiff_t n = bad * rotation_chunk;; ++n)
    if (!valid_input<Kind>(item<In::rows, In::cols>(in, n)))
      reject_input<Kind>(what, n, item<In::rows, In::cols>(in, n));
}

// Throw unless an output batch of the kernel `name` is #rows by cols.
inline void require_output_shape(const char* name, std::ptrdiff_t got_rows, std::ptrdiff_t got_cols,
                                 std::ptrdiff_t rows, std::ptrdiff_t cols) {
  require_batch_shape((std::string(name) + ": output").c_str(), got_rows, got_cols, rows, cols);
}

// out[n] = f(in[n]) for every item, after checking in[n] is a valid Kind.
//   in  #N by In::size; out: #N by Out::size, sized by the caller
template <RotationInput Kind, typename In, typename Out, typename T, typename F>
void map_rotations(const char* name, const char* what, const Eigen::Ref<const RotationRows<T>>& in,
                   Eigen::Ref<RotationRows<T>> out, F&& f) {
  require_output_shape(name, out.rows(), out.cols(), in.rows(), Out::size);
  for_each_valid<Kind, In>(name, what, in, [&](std::ptrdiff_t n, const auto& x) {
    item<Out::rows, Out::cols>(out, n) = f(x);
  });
}

// f(in[n], a[n], b[n]) for every valid item, for kernels with two results:
// f gets the output items as maps to write.
//   a  #N by OutA::size; b: #N by OutB::size, sized by the caller
template <RotationInput Kind, typename In, typename OutA, typename OutB, typename T, typename F>
void map_rotations(const char* name, const char* what, const Eigen::Ref<const RotationRows<T>>& in,
                   Eigen::Ref<RotationRows<T>> a, Eigen::Ref<RotationRows<T>> b, F&& f) {
  require_output_shape(name, a.rows(), a.cols(), in.rows(), OutA::size);
  require_output_shape(name, b.rows(), b.cols(), in.rows(), OutB::size);
  for_each_valid<Kind, In>(name, what, in, [&](std::ptrdiff_t n, const auto& x) {
    f(x, item<OutA::rows, OutA::cols>(a, n), item<OutB::rows, OutB::cols>(b, n));
  });
}

// out[n] = f(a[n], b[n]); a batch of one item applies to every item of the other.
//   a  #N (or 1) by A::size; b: #N (or 1) by B::size; out: #N by Out::size
template <RotationInput KindA, typename A, RotationInput KindB, typename B, typename Out, typename T,
          typename F>
void zip_rotations(const char* name, const char* what_a, const Eigen::Ref<const RotationRows<T>>& a,
                   const char* what_b, const Eigen::Ref<const RotationRows<T>>& b,
                   Eigen::Ref<RotationRows<T>> out, F&& f) {
  const std::string prefix = std::string(name) + ": ";
  require_batch_shape((prefix + what_a).c_str(), a.rows(), a.cols(), -1, A::size);
  require_batch_shape((prefix + what_b).c_str(), b.rows(), b.cols(), -1, B::size);
  const std::ptrdiff_t count = broadcast_rows(name, a.rows(), b.rows());
  require_output_shape(name, out.rows(), out.cols(), count, Out::size);
  const bool one_a = a.rows() == 1, one_b = b.rows() == 1;
  // Validate the batches separately so the message names the bad input.
  const auto bad_a = for_each_rotation(a.rows(), [&](std::ptrdiff_t n) {
    return valid_input<KindA>(item<A::rows, A::cols>(a, n));
  });
  if (bad_a >= 0) reject_input<KindA>(what_a, bad_a, item<A::rows, A::cols>(a, bad_a));
  const auto bad_b = for_each_rotation(b.rows(), [&](std::ptrdiff_t n) {
    return valid_input<KindB>(item<B::rows, B::cols>(b, n));
  });
  if (bad_b >= 0) reject_input<KindB>(what_b, bad_b, item<B::rows, B::cols>(b, bad_b));
  for_each_rotation(count, [&](std::ptrdiff_t n) {
    item<Out::rows, Out::cols>(out, n) = f(item<A::rows, A::cols>(a, one_a ? 0 : n), item<B::rows, B::cols>(b, one_b ? 0 : n));
    return true;
  });
}

}  // namespace marionette
