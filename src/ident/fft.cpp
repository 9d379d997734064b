#include "ident/fft.hpp"

#include <kissfft.hh>

namespace aerotune::ident_detail {

std::vector<std::complex<double>> fft(const std::vector<std::complex<double>>& x, bool inverse) {
  std::vector<std::complex<double>> out(x.size());
  if (x.empty()) return out;
  const kissfft<double> plan(x.size(), inverse);
  plan.transform(x.data(), out.data());
  return out;
}

std::size_t fast_fft_size(std::size_t n) {
  if (n <= 1) return 1;
  std::size_t best = 1;
  while (best < n) best *= 2;  // a power of two always qualifies
  for (std::size_t p5 = 1; p5 < best; p5 *= 5) {
    for (std::size_t p35 = p5; p35 < best; p35 *= 3) {
      std::size_t m = p35;
      while (m < n) m *= 2;
      if (m < best) best = m;
    }
  }
  return best;
}

}  // namespace aerotune::ident_detail
