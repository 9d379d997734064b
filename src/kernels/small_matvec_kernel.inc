// The register-blocked kernel, parameterised by the vector operations
// (Ops: Vector, kWidth, kMaskedTail, zero, broadcast, load, store, add, mul,
// and load_first<T> / store_first<T> where kMaskedTail). Included
// once per instruction set by small_matvec.cpp, inside that set's
// namespace, so each copy is compiled for its own target.
// No include guard: meant to be included more than once.

// Rows per register block: 8 vectors of partial sums plus the loads fit the
// 16 vector registers of SSE2 and AVX.
constexpr int kMaxVectors = 8;

// P full vectors of W rows plus T < W rows more, all summed over every
// column in one pass: the T rows as one masked vector where Ops has masked
// loads (kMaskedTail), else as single doubles (their chains overlap the
// vectors' work).
template <class Ops, int P, int T>
void row_block(Eigen::Index n, const double* a, Eigen::Index lda, const double* x, double* y) {
  constexpr bool masked = T > 0 && Ops::kMaskedTail;
  constexpr int single = masked ? 0 : T;
  typename Ops::Vector acc[P > 0 ? P : 1];
  typename Ops::Vector tail_vector = Ops::zero();
  double tail[single > 0 ? single : 1];
  for (int p = 0; p < P; ++p) acc[p] = Ops::zero();
  for (int t = 0; t < single; ++t) tail[t] = 0.0;
  for (Eigen::Index j = 0; j < n; ++j) {
    const double* col = a + j * lda;
    const double xj = x[j];
    const typename Ops::Vector xv = Ops::broadcast(xj);
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC unroll 8
#endif
    for (int p = 0; p < P; ++p) {
      acc[p] = Ops::add(acc[p], Ops::mul(Ops::load(col + Ops::kWidth * p), xv));
    }
    if constexpr (masked) {
      const typename Ops::Vector rest = Ops::template load_first<T>(col + Ops::kWidth * P);
      tail_vector = Ops::add(tail_vector, Ops::mul(rest, xv));
    }
    for (int t = 0; t < single; ++t) tail[t] += col[Ops::kWidth * P + t] * xj;
  }
  for (int p = 0; p < P; ++p) Ops::store(y + Ops::kWidth * p, acc[p]);
  if constexpr (masked) Ops::template store_first<T>(y + Ops::kWidth * P, tail_vector);
  for (int t = 0; t < single; ++t) y[Ops::kWidth * P + t] = tail[t];
}

using RowBlock = void (*)(Eigen::Index, const double*, Eigen::Index, const double*, double*);

// table[p][t] = row_block<Ops, p, t>.
template <class Ops, int P, int... T>
constexpr std::array<RowBlock, sizeof...(T)> row_blocks_for(std::integer_sequence<int, T...>) {
  return {&row_block<Ops, P, T>...};
}
template <class Ops, int... P>
constexpr auto row_block_table(std::integer_sequence<int, P...>) {
  return std::array<std::array<RowBlock, Ops::kWidth>, sizeof...(P)>{
      row_blocks_for<Ops, P>(std::make_integer_sequence<int, Ops::kWidth>())...};
}

template <class Ops>
void matvec(Eigen::Index m, Eigen::Index n, const double* a, Eigen::Index lda, const double* x,
            double* y) {
  static constexpr auto table =
      row_block_table<Ops>(std::make_integer_sequence<int, kMaxVectors + 1>());
  constexpr Eigen::Index block_rows = Ops::kWidth * kMaxVectors;
  Eigen::Index i = 0;
  for (; m - i > block_rows; i += block_rows) table[kMaxVectors][0](n, a + i, lda, x, y + i);
  const Eigen::Index rest = m - i;
  table[rest / Ops::kWidth][rest % Ops::kWidth](n, a + i, lda, x, y + i);
}

