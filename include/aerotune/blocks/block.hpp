// A controller block: a small discrete LTI element with named ports and
// named parameters, each tunable (bounds, start value) or fixed.
//
// A concrete block only says how its parameters map to a discrete
// realisation (A, B, C, D) and to the derivative of that realisation with
// respect to each parameter. From those, this base class gives the frequency
// response and its parameter derivatives, allocation-free once warmed up:
//   G(z)      = C (zI - A)^-1 B + D
//   dG/dp     = dC X B + C X dA X B + C X dB + dD,   X = (zI - A)^-1
// A block knows nothing of the diagram it sits in.
//
// Thread safety: the const evaluation methods use per-block scratch, so one
// block must not be evaluated from two threads at once; clone() per thread.
#pragma once

#include <Eigen/Dense>
#include <complex>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "aerotune/blocks/block_options.hpp"
#include "aerotune/lti/state_space.hpp"

namespace aerotune {

struct Parameter {
  std::string name;      // local name, e.g. "kP"; the diagram prefixes the block's axis
  double value = 0.0;    // current value (the start value for a tunable one)
  bool tunable = false;
  double lower = -1e300;  // bounds, used when tunable
  double upper = 1e300;
  std::string unit;       // free text, e.g. "Hz"
  std::string description;  // one line, for docs and `spec expand`
};

// Derivative of a realisation with respect to one parameter (same shapes).
// build() may leave a matrix empty for "does not depend on this parameter";
// the base class then stores zeros, so realization_derivative() always has
// the realisation's shapes.
struct RealizationDerivative {
  Eigen::MatrixXd da, db, dc, dd;
};

class Block {
 public:
  virtual ~Block() = default;

  virtual std::string type() const = 0;          // "pid", "notch", ...
  virtual std::unique_ptr<Block> clone() const = 0;
  // The structural options the block was made with that differ from its
  // type's defaults (block_options.hpp), for `spec expand`.
  virtual OptionValues option_values() const { return {}; }

  const std::string& name() const { return name_; }
  const Channels& inputs() const { return inputs_; }    // local port names, e.g. "e_angle"
  const Channels& outputs() const { return outputs_; }  // e.g. "u"
  double sample_time() const { return ts_; }
  // Index of a named port; throws InputError with did-you-mean.
  int input_index(const std::string& port) const;
  int output_index(const std::string& port) const;

  const std::vector<Parameter>& parameters() const { return parameters_; }
  int num_parameters() const { return static_cast<int>(parameters_.size()); }
  int parameter_index(const std::string& name) const;  // throws InputError with did-you-mean
  Eigen::VectorXd parameter_values() const;            // in parameters() order
  // Sets parameter values and recomputes the cached realisation. Throws
  // InputError for a value the block cannot realise (e.g. a notch with
  // negative damping) or that is not finite; the block is then left unchanged.
  void set_parameter(int index, double value);
  void set_parameters(const Eigen::VectorXd& values);  // all, in parameters() order
  // Marks a parameter tunable within [lower, upper] or fixed. Throws
  // InputError unless lower <= value <= upper (when tunable) and lower < upper.
  void set_tunable(int index, bool tunable, double lower = -1e300, double upper = 1e300);

  // Realisation at the current parameter values (discrete, sample_time()).
  const StateSpace& realization() const { return realization_; }
  const RealizationDerivative& realization_derivative(int parameter) const {
    return derivatives_[parameter];
  }
  int num_states() const { return realization_.num_states(); }
  // Changes whenever the realisation is rebuilt (set_parameter,
  // set_parameters), never otherwise; unique in the process, so equal
  // revisions mean the same realisation. Lets callers cache responses.
  std::uint64_t revision() const { return revision_; }

  // Has direct feedthrough from input `input` to output `output` for some
  // parameter value (structurally: D(output, input) != 0 now, or some dD/dp
  // has that entry nonzero); used to detect algebraic loops. Blocks whose
  // nonlinear (simulation) map feeds through where D does not override it.
  virtual bool has_feedthrough(int input, int output) const;
  // Feedthrough from any input to any output.
  bool has_feedthrough() const;

  // Frequency response at the complex point z into `out` (outputs x inputs).
  // At a pole of the block (e.g. z = 1 for an integrator) the result is not
  // finite. No allocation once `out` has the right size.
  void frequency_response(std::complex<double> z, Eigen::MatrixXcd& out) const;
  // The response at `count` points at once (a multiple of 4; z_re[l],
  // z_im[l]) into re and im: entry (i, j) of point l at
  // [(i * inputs + j) * count + l]. Each point's value is frequency_response's
  // to the bit; a block with one or two states computes four points per
  // vector. No allocation once the scratch has the block's shape.
  void frequency_response_lanes(const double* z_re, const double* z_im, int count, double* re,
                                double* im) const;
  // Derivative of the frequency response with respect to parameter `p`.
  void frequency_response_derivative(std::complex<double> z, int p, Eigen::MatrixXcd& out) const;
  // A block without states (a sum, a gain, a linearised saturation)
  // responds with D at every frequency: that matrix, valid for the block's
  // lifetime and current after every parameter change, or null for a block
  // with states. Same values as frequency_response().
  const Eigen::MatrixXcd* constant_response() const {
    return realization_.num_states() == 0 ? &d_c_ : nullptr;
  }

 protected:
  // Throws InputError when the sample time is not > 0 or parameter names repeat.
  Block(std::string name, double sample_time, Channels inputs, Channels outputs,
        std::vector<Parameter> parameters);
  Block(const Block&) = default;
  Block& operator=(const Block&) = default;

  // Called after parameters change: returns the realisation and fills one
  // derivative per parameter. Throws InputError for unrealisable values.
  virtual StateSpace build(std::vector<RealizationDerivative>& derivatives) const = 0;
  // Subclasses call this at the end of their constructor. Strong guarantee:
  // on a throw nothing changes.
  void rebuild();

  // Value of parameter `index` (shorthand for build()).
  double value(int index) const { return parameters_[index].value; }
  // Throws InputError "block 'NAME' (TYPE): MESSAGE" unless `ok`; for the
  // value checks in build().
  void require(bool ok, const std::string& message) const;

  std::vector<Parameter> parameters_;

 private:
  // Fills the scratch for point z (LU of zI - A, X B and, if asked, C X),
  // reusing it when z is the last point seen.
  void prepare(std::complex<double> z, bool need_c_x) const;

  std::string name_;
  double ts_;
  Channels inputs_, outputs_;
  StateSpace realization_;
  std::vector<RealizationDerivative> derivatives_;
  // Complex copies of the realisation and its derivatives, so the evaluation
  // multiplies complex by complex into preallocated storage.
  Eigen::MatrixXcd b_c_, c_c_, d_c_;
  struct ComplexDerivative {
    Eigen::MatrixXcd da, db, dc, dd;
    bool has_da = false, has_db = false, has_dc = false, has_dd = false;
  };
  std::vector<ComplexDerivative> derivatives_c_;
  mutable Eigen::MatrixXcd x_b_;      // scratch: (zI - A)^-1 B
  mutable Eigen::MatrixXcd c_x_;      // scratch: C (zI - A)^-1
  mutable Eigen::MatrixXcd x_;        // scratch: (zI - A)^-1
  Eigen::MatrixXcd eye_;              // identity, to solve for x_ without temporaries
  mutable Eigen::MatrixXcd tmp_;      // scratch: dA X B
  mutable Eigen::PartialPivLU<Eigen::MatrixXcd> lu_;
  mutable Eigen::MatrixXcd zi_a_;
  mutable std::complex<double> last_z_{0.0, 0.0};
  mutable bool have_x_b_ = false;  // lu_, x_b_ valid for last_z_
  mutable bool have_c_x_ = false;  // x_, c_x_ valid for last_z_
  mutable Eigen::MatrixXcd lanes_scratch_;  // frequency_response_lanes, more than 2 states
  std::uint64_t revision_ = 0;     // set by rebuild()
  static std::uint64_t next_revision();
};

}  // namespace aerotune
