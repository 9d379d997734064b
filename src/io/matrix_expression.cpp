#include "io/matrix_expression.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>

#include "aerotune/core/suggest.hpp"

namespace aerotune::io_detail {

namespace {

class Parser {
 public:
  Parser(const std::string& text, const std::vector<std::string>& names)
      : text_(text), names_(names) {}

  bool parse(MatrixExpression* out, std::string* error) {
    skip_blanks();
    if (at_end()) return fail("empty expression", error);
    bool first = true;
    while (!at_end()) {
      double sign = 1.0;
      if (peek() == '+' || peek() == '-') {
        sign = peek() == '-' ? -1.0 : 1.0;
        ++pos_;
        skip_blanks();
      } else if (!first) {
        return fail(expected("'+', '-', '*' or '/'"), error);
      }
      ExpressionTerm term;
      term.coefficient = sign;
      if (!factor(&term, false, error)) return false;
      while (!at_end() && (peek() == '*' || peek() == '/')) {
        const bool divide = peek() == '/';
        ++pos_;
        skip_blanks();
        if (!factor(&term, divide, error)) return false;
      }
      out->terms.push_back(std::move(term));
      first = false;
    }
    return true;
  }

 private:
  bool at_end() const { return pos_ >= text_.size(); }
  char peek() const { return text_[pos_]; }
  void skip_blanks() {
    while (!at_end() && std::isspace(static_cast<unsigned char>(peek()))) ++pos_;
  }
  std::string expected(const char* what) const {
    return fmt::format("expected {} at character {} of '{}'", what, pos_ + 1, text_);
  }
  static bool fail(const std::string& message, std::string* error) {
    *error = message;
    return false;
  }

  // One factor into `term`: a leading number of a term becomes its
  // coefficient (so `2*Lb` is 2 times Lb), every later one a factor, kept
  // in written order.
  bool factor(ExpressionTerm* term, bool divide, std::string* error) {
    if (at_end()) return fail(expected("a number or a parameter name"), error);
    const unsigned char c = static_cast<unsigned char>(peek());
    ExpressionFactor f;
    f.divide = divide;
    if (std::isdigit(c) || c == '.') {
      const char* begin = text_.c_str() + pos_;
      char* end = nullptr;
      const double v = std::strtod(begin, &end);
      if (end == begin || !std::isfinite(v)) {
        return fail(expected("a finite number"), error);
      }
      pos_ += static_cast<std::size_t>(end - begin);
      if (term->factors.empty() && !divide && term->coefficient == 1.0) {
        term->coefficient = v;
      } else if (term->factors.empty() && !divide && term->coefficient == -1.0) {
        term->coefficient = -v;
      } else {
        f.number = v;
        term->factors.push_back(f);
      }
    } else if (std::isalpha(c) || c == '_') {
      const std::size_t start = pos_;
      while (!at_end() && (std::isalnum(static_cast<unsigned char>(peek())) || peek() == '_')) ++pos_;
      const std::string name = text_.substr(start, pos_ - start);
      const auto it = std::find(names_.begin(), names_.end(), name);
      if (it == names_.end()) {
        return fail(fmt::format("unknown parameter '{}'{}{}", name, did_you_mean(name, names_),
                                names_.empty() ? " (the model declares no parameters)" : ""),
                    error);
      }
      f.parameter = static_cast<int>(it - names_.begin());
      term->factors.push_back(f);
    } else {
      return fail(expected("a number or a parameter name"), error);
    }
    skip_blanks();
    return true;
  }

  const std::string& text_;
  const std::vector<std::string>& names_;
  std::size_t pos_ = 0;
};

}  // namespace

bool parse_matrix_expression(const std::string& text,
                             const std::vector<std::string>& parameter_names,
                             MatrixExpression* expression, std::string* error) {
  MatrixExpression out;
  if (!Parser(text, parameter_names).parse(&out, error)) return false;
  *expression = std::move(out);
  return true;
}

}  // namespace aerotune::io_detail
