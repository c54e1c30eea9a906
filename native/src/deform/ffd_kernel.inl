// The FFD kernel proper, included by ffd.cpp once per instruction set (plain
// x86-64, AVX2+FMA and AVX-512), each time inside its own namespace that defines
// kVecBytes (the native vector width); it uses Lattice<A> and kMaxPoints from
// ffd.cpp. Not a public header.
//
// Everything runs on explicit native-width vectors (GCC/Clang vector
// extension): a step handles W = NV * (lanes per vector) vertices, one vertex
// per lane, so the work vectorises whatever the (runtime) degrees are.

// Vectors per coordinate in a step: two, so each broadcast control value feeds
// two multiply-adds; one for 512-bit vectors (as fast, and half the registers).
constexpr int NV = kVecBytes >= 64 ? 1 : 2;

template <typename A>
struct Simd {
  typedef A Vec __attribute__((vector_size(kVecBytes)));
  static constexpr int E = kVecBytes / int(sizeof(A));  // lanes per vector
  static constexpr int W = NV * E;                      // vertices per step
};

// Deform `count` <= W vertices (rows of v, stride vs) into o (stride os). N > 0
// fixes the points per axis at compile time (all three equal), N == 0 reads them.
template <int N, typename A, typename T>
inline void deform_step(const Lattice<A>& L, const T* v, Eigen::Index vs, T* o, Eigen::Index os,
                        int count) {
  using Vec = typename Simd<A>::Vec;
  constexpr int E = Simd<A>::E, W = Simd<A>::W;
  alignas(64) A buf[3][W];
  for (int l = 0; l < W; ++l) {
    const T* r = v + (l < count ? l : 0) * vs;  // pad a short step with its first vertex
    for (int a = 0; a < 3; ++a) buf[a][l] = static_cast<A>(r[a]);
  }
  Vec p[3][NV];
  std::memcpy(p, buf, sizeof p);

  // Where to evaluate (c, in normalised box coordinates) and how much of the
  // displacement to apply (w), per lane.
  const Vec zero = {}, one = zero + 1;
  // "Inside" tolerates the rounding error of x itself (input rounding included),
  // so vertices placed on a face of the box count as inside.
  constexpr A tol = 8 * std::numeric_limits<T>::epsilon();
  const auto abs = [&](const Vec& y) { return y < zero ? -y : y; };
  Vec c[3][NV], w[NV];
  bool any = false;
  for (int q = 0; q < NV; ++q) {
    Vec dist2 = zero, inside = one;
    for (int a = 0; a < 3; ++a) {
      const auto& m = L.to_box[a];
      const Vec t0 = m[0] * p[0][q], t1 = m[1] * p[1][q], t2 = m[2] * p[2][q];
      const Vec x = t0 + t1 + t2 + m[3];
      Vec ca = x < zero ? zero : x;
      ca = ca > one ? one : ca;
      const Vec e = x - ca;
      inside = abs(e) <= tol * (abs(t0) + abs(t1) + abs(t2) + std::abs(m[3])) ? inside : zero;
      dist2 += (e * L.extent[a]) * (e * L.extent[a]);
      c[a][q] = L.outside == FfdOutside::extrapolated ? x : ca;
    }
    if (L.outside == FfdOutside::unaffected) {
      w[q] = inside;
    } else {
      w[q] = one;
      if (L.inv_falloff > 0) {
        for (int e = 0; e < E; ++e)
          if (dist2[e] > 0) {
            const A t = std::min(std::sqrt(dist2[e]) * L.inv_falloff, A(1));
            w[q][e] = (1 - t) * (1 - t) * (1 + 2 * t);
          }
        // Lanes that end up unaffected are evaluated in the box, never far out.
        for (int a = 0; a < 3; ++a) {
          const Vec ca = c[a][q] < zero ? zero : c[a][q];
          c[a][q] = w[q] > zero ? c[a][q] : (ca > one ? one : ca);
        }
      }
    }
    for (int e = 0; e < E; ++e) any |= w[q][e] != 0;
  }

  Vec res[3][NV] = {};
  if (any) {
    const int nu = N ? N : L.points[0], nv = N ? N : L.points[1], nw = N ? N : L.points[2];
    alignas(64) Vec bu[NV][kMaxPoints], bv[NV][kMaxPoints], bw[NV][kMaxPoints];
    for (int q = 0; q < NV; ++q) {
      bernstein_basis<Vec, A>(nu - 1, c[0][q], bu[q]);
      bernstein_basis<Vec, A>(nv - 1, c[1][q], bv[q]);
      bernstein_basis<Vec, A>(nw - 1, c[2][q], bw[q]);
    }
    // Contract the tensor product one axis at a time, u first (contiguous in disp):
    // su = sum_i D_ijk Bu_i, sv = sum_j su Bv_j, res = sum_k sv Bw_k.
    const A* d = L.disp.data();
    for (int k = 0; k < nw; ++k) {
      Vec sv[3][NV] = {};
      for (int j = 0; j < nv; ++j, d += 3 * nu) {
        Vec su[3][NV] = {};
        for (int i = 0; i < nu; ++i)
          for (int a = 0; a < 3; ++a) {
            const A di = d[3 * i + a];
            for (int q = 0; q < NV; ++q) su[a][q] += di * bu[q][i];
          }
        for (int a = 0; a < 3; ++a)
          for (int q = 0; q < NV; ++q) sv[a][q] += su[a][q] * bv[q][j];
      }
      for (int a = 0; a < 3; ++a)
        for (int q = 0; q < NV; ++q) res[a][q] += sv[a][q] * bw[q][k];
    }
  }
  for (int a = 0; a < 3; ++a)
    for (int q = 0; q < NV; ++q) p[a][q] += w[q] * res[a][q];
  std::memcpy(buf, p, sizeof p);
  for (int l = 0; l < count; ++l)
    for (int a = 0; a < 3; ++a) o[l * os + a] = static_cast<T>(buf[a][l]);
}

template <int N, typename A, typename T>
void deform_steps(const Lattice<A>& L, const T* v, Eigen::Index vs, T* o, Eigen::Index os,
                  Eigen::Index n) {
  constexpr int W = Simd<A>::W;
  for (Eigen::Index first = 0; first < n; first += W)
    deform_step<N>(L, v + first * vs, vs, o + first * os, os,
                   static_cast<int>(std::min<Eigen::Index>(W, n - first)));
}

// Deform rows [0, n) of v into o, W at a time. The common small cubes (2, 3 or 4
// points on every axis) get fully unrolled loops: about 20% faster at 4x4x4.
template <typename A, typename T>
void deform_range(const Lattice<A>& L, const T* v, Eigen::Index vs, T* o, Eigen::Index os,
                  Eigen::Index n) {
  const int* p = L.points;
  const int cube = p[0] == p[1] && p[1] == p[2] ? p[0] : 0;
  switch (cube) {
    case 2: return deform_steps<2>(L, v, vs, o, os, n);
    case 3: return deform_steps<3>(L, v, vs, o, os, n);
    case 4: return deform_steps<4>(L, v, vs, o, os, n);
    default: return deform_steps<0>(L, v, vs, o, os, n);
  }
}
