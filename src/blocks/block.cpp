#include "aerotune/blocks/block.hpp"

#include <fmt/format.h>

#include <atomic>
#include <cmath>
#include <set>
#include <utility>

#include "aerotune/core/error.hpp"
#include "aerotune/core/suggest.hpp"
#include "kernels/complex_arithmetic.hpp"
#include "kernels/instruction_sets.hpp"
#include "kernels/lanes.hpp"

// GCC notes at each lane helper's call that a 32-byte vector would be
// returned differently without AVX: none is, the helpers are always inlined.
#if defined(__GNUC__)
#pragma GCC diagnostic ignored "-Wpsabi"
#endif

namespace aerotune {

namespace {

using Complex = std::complex<double>;
using kernels::complex_mul;
using kernels::complex_reciprocal;

std::vector<std::string> parameter_names(const std::vector<Parameter>& parameters) {
  std::vector<std::string> names;
  names.reserve(parameters.size());
  for (const auto& p : parameters) names.push_back(p.name);
  return names;
}

int find_port(const Channels& ports, const std::string& port, const std::string& block,
              const char* group) {
  for (std::size_t i = 0; i < ports.size(); ++i) {
    if (ports[i].name == port) return static_cast<int>(i);
  }
  throw InputError(fmt::format("block '{}' has no {} port '{}'{}", block, group, port,
                               did_you_mean(port, channel_names(ports))));
}

// Resizes only when the shape differs, so repeated calls do not allocate.
void ensure_size(Eigen::MatrixXcd& m, Eigen::Index rows, Eigen::Index cols) {
  if (m.rows() != rows || m.cols() != cols) m.resize(rows, cols);
}


// r * z for real r: the complex product with a zero imaginary part, to the
// sign of a zero, at half the cost.
Complex real_times(double r, const Complex& z) { return {r * z.real(), r * z.imag()}; }

// out = x b for complex x and real b (out already has the shape).
void real_right_product(const Eigen::MatrixXcd& x, const Eigen::MatrixXd& b,
                        Eigen::MatrixXcd& out) {
  for (Eigen::Index j = 0; j < b.cols(); ++j) {
    for (Eigen::Index i = 0; i < x.rows(); ++i) {
      Complex sum(0.0);
      for (Eigen::Index k = 0; k < x.cols(); ++k) sum += real_times(b(k, j), x(i, k));
      out(i, j) = sum;
    }
  }
}

// x = (zI - A)^-1 for a 1x1 or 2x2 A (x already has that shape): the
// adjugate over the determinant.
void small_inverse(const Eigen::MatrixXd& a, Complex z, Eigen::MatrixXcd& x) {
  if (a.rows() == 1) {
    x(0, 0) = complex_reciprocal(z - a(0, 0));
    return;
  }
  const Complex m00 = z - a(0, 0), m11 = z - a(1, 1);
  const double m01 = -a(0, 1), m10 = -a(1, 0);
  const Complex inv_det = complex_reciprocal(complex_mul(m00, m11) - m01 * m10);
  x(0, 0) = complex_mul(m11, inv_det);
  x(0, 1) = -m01 * inv_det;
  x(1, 0) = -m10 * inv_det;
  x(1, 1) = complex_mul(m00, inv_det);
}

[[noreturn]] void internal_error(const std::string& message) {
  throw Error(ErrorKind::kInternal, message);
}

}  // namespace

Block::Block(std::string name, double sample_time, Channels inputs, Channels outputs,
             std::vector<Parameter> parameters)
    : parameters_(std::move(parameters)),
      name_(std::move(name)),
      ts_(sample_time),
      inputs_(std::move(inputs)),
      outputs_(std::move(outputs)) {
  if (!(std::isfinite(ts_) && ts_ > 0.0)) {
    throw InputError(
        fmt::format("block '{}': sample time must be > 0 s and finite, got {}", name_, ts_));
  }
  std::set<std::string> seen;
  for (const auto& p : parameters_) {
    if (!seen.insert(p.name).second) {
      internal_error(fmt::format("block '{}': duplicate parameter '{}'", name_, p.name));
    }
  }
}

int Block::input_index(const std::string& port) const {
  return find_port(inputs_, port, name_, "input");
}

int Block::output_index(const std::string& port) const {
  return find_port(outputs_, port, name_, "output");
}

int Block::parameter_index(const std::string& name) const {
  for (std::size_t i = 0; i < parameters_.size(); ++i) {
    if (parameters_[i].name == name) return static_cast<int>(i);
  }
  const auto names = parameter_names(parameters_);
  std::string known = names.empty() ? std::string("it has none") : fmt::format("known: {}", fmt::join(names, ", "));
  throw InputError(fmt::format("block '{}' ({}) has no parameter '{}'{}; {}", name_, type(), name,
                               did_you_mean(name, names), known));
}

Eigen::VectorXd Block::parameter_values() const {
  Eigen::VectorXd values(num_parameters());
  for (int i = 0; i < num_parameters(); ++i) values[i] = parameters_[i].value;
  return values;
}

void Block::require(bool ok, const std::string& message) const {
  if (!ok) throw InputError(fmt::format("block '{}' ({}): {}", name_, type(), message));
}

void Block::set_parameter(int index, double value) {
  if (index < 0 || index >= num_parameters()) {
    internal_error(fmt::format("block '{}': parameter index {} out of range [0, {})", name_,
                               index, num_parameters()));
  }
  require(std::isfinite(value),
          fmt::format("{} must be finite, got {}", parameters_[index].name, value));
  const double old = parameters_[index].value;
  parameters_[index].value = value;
  try {
    rebuild();
  } catch (...) {
    parameters_[index].value = old;
    throw;
  }
}

void Block::set_parameters(const Eigen::VectorXd& values) {
  if (values.size() != num_parameters()) {
    internal_error(fmt::format("block '{}': {} parameter values given for {} parameters", name_,
                               values.size(), num_parameters()));
  }
  for (int i = 0; i < num_parameters(); ++i) {
    require(std::isfinite(values[i]),
            fmt::format("{} must be finite, got {}", parameters_[i].name, values[i]));
  }
  const Eigen::VectorXd old = parameter_values();
  for (int i = 0; i < num_parameters(); ++i) parameters_[i].value = values[i];
  try {
    rebuild();
  } catch (...) {
    for (int i = 0; i < num_parameters(); ++i) parameters_[i].value = old[i];
    throw;
  }
}

void Block::set_tunable(int index, bool tunable, double lower, double upper) {
  if (index < 0 || index >= num_parameters()) {
    internal_error(fmt::format("block '{}': parameter index {} out of range [0, {})", name_,
                               index, num_parameters()));
  }
  Parameter& p = parameters_[index];
  if (tunable) {
    require(!std::isnan(lower) && !std::isnan(upper) && lower < upper,
            fmt::format("bounds of {} must satisfy lower < upper, got [{}, {}]", p.name, lower,
                        upper));
    require(lower <= p.value && p.value <= upper,
            fmt::format("start value of {} = {} is outside its bounds [{}, {}]", p.name, p.value,
                        lower, upper));
  }
  p.tunable = tunable;
  p.lower = lower;
  p.upper = upper;
}

void Block::rebuild() {
  // Everything is built into locals first and swapped in at the end, so a
  // throw (bad value or allocation failure) leaves the block as it was.
  std::vector<RealizationDerivative> derivatives(parameters_.size());
  StateSpace realization = build(derivatives);

  const Eigen::Index n = realization.num_states();
  const Eigen::Index m = realization.num_inputs();
  const Eigen::Index p = realization.num_outputs();
  if (m != static_cast<Eigen::Index>(inputs_.size()) ||
      p != static_cast<Eigen::Index>(outputs_.size())) {
    internal_error(fmt::format("block '{}' ({}): realisation has {} inputs and {} outputs, ports "
                               "say {} and {}",
                               name_, type(), m, p, inputs_.size(), outputs_.size()));
  }
  if (!realization.is_discrete() || realization.sample_time() != ts_) {
    internal_error(fmt::format("block '{}' ({}): realisation has sample time {}, expected {}",
                               name_, type(), realization.sample_time(), ts_));
  }
  std::vector<ComplexDerivative> derivatives_c(derivatives.size());
  for (std::size_t k = 0; k < derivatives.size(); ++k) {
    auto& d = derivatives[k];
    // An empty matrix means "does not depend on this parameter".
    if (d.da.size() == 0) d.da = Eigen::MatrixXd::Zero(n, n);
    if (d.db.size() == 0) d.db = Eigen::MatrixXd::Zero(n, m);
    if (d.dc.size() == 0) d.dc = Eigen::MatrixXd::Zero(p, n);
    if (d.dd.size() == 0) d.dd = Eigen::MatrixXd::Zero(p, m);
    if (d.da.rows() != n || d.da.cols() != n || d.db.rows() != n || d.db.cols() != m ||
        d.dc.rows() != p || d.dc.cols() != n || d.dd.rows() != p || d.dd.cols() != m) {
      internal_error(fmt::format("block '{}' ({}): derivative for '{}' has the wrong shape", name_,
                                 type(), parameters_[k].name));
    }
    auto& c = derivatives_c[k];
    c.da = d.da.cast<Complex>();
    c.db = d.db.cast<Complex>();
    c.dc = d.dc.cast<Complex>();
    c.dd = d.dd.cast<Complex>();
    c.has_da = !d.da.isZero(0.0);
    c.has_db = !d.db.isZero(0.0);
    c.has_dc = !d.dc.isZero(0.0);
    c.has_dd = !d.dd.isZero(0.0);
  }
  Eigen::MatrixXcd b_c = realization.b().cast<Complex>();
  Eigen::MatrixXcd c_c = realization.c().cast<Complex>();
  Eigen::MatrixXcd d_c = realization.d().cast<Complex>();
  // Scratch keeps its shape across rebuilds (a block's dimensions are fixed).
  Eigen::MatrixXcd x_b, c_x, x, tmp, zi_a, eye;
  const bool resize = x_b_.rows() != n || x_b_.cols() != m || c_x_.rows() != p;
  if (resize) {
    x_b.resize(n, m);
    c_x.resize(p, n);
    x.resize(n, n);
    tmp.resize(n, m);
    zi_a.resize(n, n);
    eye = Eigen::MatrixXcd::Identity(n, n);
  }

  // Commit: swaps do not throw.
  realization_ = std::move(realization);
  derivatives_.swap(derivatives);
  derivatives_c_.swap(derivatives_c);
  b_c_.swap(b_c);
  c_c_.swap(c_c);
  d_c_.swap(d_c);
  if (resize) {
    x_b_.swap(x_b);
    c_x_.swap(c_x);
    x_.swap(x);
    tmp_.swap(tmp);
    zi_a_.swap(zi_a);
    eye_.swap(eye);
    lu_ = Eigen::PartialPivLU<Eigen::MatrixXcd>(static_cast<Eigen::Index>(n));
  }
  have_x_b_ = false;
  have_c_x_ = false;
  revision_ = next_revision();
}

std::uint64_t Block::next_revision() {
  // Process-wide, so that a revision names one realisation of one block
  // even across blocks and their clones (a clone keeps its source's until
  // it changes).
  static std::atomic<std::uint64_t> counter{0};
  return ++counter;
}

bool Block::has_feedthrough(int input, int output) const {
  if (realization_.d()(output, input) != 0.0) return true;
  for (const auto& d : derivatives_) {
    if (d.dd(output, input) != 0.0) return true;
  }
  return false;
}

bool Block::has_feedthrough() const {
  for (int i = 0; i < static_cast<int>(inputs_.size()); ++i) {
    for (int o = 0; o < static_cast<int>(outputs_.size()); ++o) {
      if (has_feedthrough(i, o)) return true;
    }
  }
  return false;
}

void Block::prepare(Complex z, bool need_c_x) const {
  const Eigen::Index n = realization_.num_states();
  if (n == 1 || n == 2) {
    // Closed-form inverse: the generic LU costs ~20x more than the
    // arithmetic at this size, and most controller blocks have 1 or 2 states.
    if (!(have_x_b_ && z == last_z_)) {
      small_inverse(realization_.a(), z, x_);
      real_right_product(x_, realization_.b(), x_b_);
      last_z_ = z;
      have_x_b_ = true;
      have_c_x_ = false;
    }
    if (need_c_x && !have_c_x_) {
      c_x_.noalias() = c_c_.lazyProduct(x_);
      have_c_x_ = true;
    }
    return;
  }
  if (!(have_x_b_ && z == last_z_)) {
    have_x_b_ = false;
    have_c_x_ = false;
    if (realization_.num_states() > 0) {
      zi_a_ = -realization_.a().cast<Complex>();
      zi_a_.diagonal().array() += z;
      lu_.compute(zi_a_);
      x_b_ = lu_.solve(b_c_);  // solving into preallocated storage does not allocate
    }
    last_z_ = z;
    have_x_b_ = true;
  }
  if (need_c_x && !have_c_x_) {
    if (realization_.num_states() > 0) {
      x_ = lu_.solve(eye_);  // (lu_.inverse() would allocate a temporary)
      c_x_.noalias() = c_c_ * x_;
    }
    have_c_x_ = true;
  }
}

void Block::frequency_response(Complex z, Eigen::MatrixXcd& out) const {
  ensure_size(out, realization_.num_outputs(), realization_.num_inputs());
  const Eigen::Index n = realization_.num_states();
  if (n == 1 || n == 2) {
    // D + C (X B) in plain loops with the real C and D: at this size Eigen's
    // product dispatch costs more than the arithmetic.
    prepare(z, false);
    const Eigen::MatrixXd& c = realization_.c();
    const Eigen::MatrixXd& d = realization_.d();
    for (Eigen::Index j = 0; j < out.cols(); ++j) {
      for (Eigen::Index i = 0; i < out.rows(); ++i) {
        Complex sum(0.0);
        for (Eigen::Index k = 0; k < n; ++k) sum += real_times(c(i, k), x_b_(k, j));
        out(i, j) = Complex(d(i, j) + sum.real(), sum.imag());
      }
    }
    return;
  }
  out = d_c_;
  if (n == 0) return;
  prepare(z, false);
  out.noalias() += c_c_ * x_b_;
}

namespace {

// frequency_response's one- and two-state path on four points per vector:
// small_inverse, real_right_product and D + C (X B), each operation theirs
// in their order (complex minus real leaves the imaginary part; a real
// times a complex scales both parts; sums start from zero).
AEROTUNE_VECTOR_CLONES void small_response_lanes(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                                 const Eigen::MatrixXd& c, const Eigen::MatrixXd& d,
                                                 const double* z_re, const double* z_im, int count,
                                                 double* re, double* im) {
  using namespace kernels::lanes;
  const Eigen::Index n = a.rows(), m = b.cols(), p = c.rows();
  const Complex4 zero{splat(0.0), splat(0.0)};
  for (int g = 0; g < count; g += 4) {
    const Complex4 z = load(z_re + g, z_im + g);
    Complex4 x[2][2];
    if (n == 1) {
      x[0][0] = reciprocal(Complex4{z.re - splat(a(0, 0)), z.im});
    } else {
      const Complex4 m00{z.re - splat(a(0, 0)), z.im}, m11{z.re - splat(a(1, 1)), z.im};
      const double m01 = -a(0, 1), m10 = -a(1, 0);
      const Complex4 prod = mul(m00, m11);
      const Complex4 inv_det = reciprocal(Complex4{prod.re - splat(m01 * m10), prod.im});
      x[0][0] = mul(m11, inv_det);
      x[0][1] = scale(-m01, inv_det);
      x[1][0] = scale(-m10, inv_det);
      x[1][1] = mul(m00, inv_det);
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      Complex4 xb[2];
      for (Eigen::Index i = 0; i < n; ++i) {
        Complex4 sum = zero;
        for (Eigen::Index k = 0; k < n; ++k) sum = add(sum, scale(b(k, j), x[i][k]));
        xb[i] = sum;
      }
      for (Eigen::Index i = 0; i < p; ++i) {
        Complex4 sum = zero;
        for (Eigen::Index k = 0; k < n; ++k) sum = add(sum, scale(c(i, k), xb[k]));
        const std::size_t at = (static_cast<std::size_t>(i) * m + j) * count + g;
        store(re + at, im + at, Complex4{splat(d(i, j)) + sum.re, sum.im});
      }
    }
  }
}

}  // namespace

void Block::frequency_response_lanes(const double* z_re, const double* z_im, int count,
                                     double* re, double* im) const {
  const Eigen::Index n = realization_.num_states();
  const Eigen::Index m = realization_.num_inputs(), p = realization_.num_outputs();
  if (count % 4 != 0) {
    internal_error(fmt::format("block '{}': {} lanes is not a multiple of 4", name_, count));
  }
  if (n == 1 || n == 2) {
    small_response_lanes(realization_.a(), realization_.b(), realization_.c(), realization_.d(), z_re,
                         z_im, count, re, im);
    return;
  }
  for (int l = 0; l < count; ++l) {
    frequency_response(Complex(z_re[l], z_im[l]), lanes_scratch_);
    for (Eigen::Index i = 0; i < p; ++i) {
      for (Eigen::Index j = 0; j < m; ++j) {
        const std::size_t at = (static_cast<std::size_t>(i) * m + j) * count + l;
        re[at] = lanes_scratch_(i, j).real();
        im[at] = lanes_scratch_(i, j).imag();
      }
    }
  }
}

void Block::frequency_response_derivative(Complex z, int p, Eigen::MatrixXcd& out) const {
  if (p < 0 || p >= num_parameters()) {
    internal_error(fmt::format("block '{}': parameter index {} out of range [0, {})", name_, p,
                               num_parameters()));
  }
  ensure_size(out, realization_.num_outputs(), realization_.num_inputs());
  const ComplexDerivative& d = derivatives_c_[p];
  out = d.dd;  // zeros when D does not depend on p
  if (realization_.num_states() == 0) return;
  if (!(d.has_da || d.has_db || d.has_dc)) return;
  prepare(z, d.has_da || d.has_db);
  // dG = dC X B + C X dA X B + C X dB + dD
  if (d.has_dc) out.noalias() += d.dc * x_b_;
  if (d.has_da) {
    tmp_.noalias() = d.da * x_b_;
    out.noalias() += c_x_ * tmp_;
  }
  if (d.has_db) out.noalias() += c_x_ * d.db;
}

}  // namespace aerotune
