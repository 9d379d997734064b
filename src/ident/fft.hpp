// The module's FFT: kissfft's C++ template (Debian's libkissfft-dev, BSD-3)
// in double precision. Private to src/ident.
#pragma once

#include <complex>
#include <cstddef>
#include <vector>

namespace aerotune::ident_detail {

// X_k = sum_n x_n exp(-+ 2 pi j k n / N) (inverse: the + sign), unscaled.
std::vector<std::complex<double>> fft(const std::vector<std::complex<double>>& x, bool inverse);

// The smallest 2^a 3^b 5^c >= n: sizes kissfft factors into its fast radices.
std::size_t fast_fft_size(std::size_t n);

}  // namespace aerotune::ident_detail
