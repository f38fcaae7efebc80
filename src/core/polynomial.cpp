#include "saga/core/polynomial.hpp"

#include <algorithm>
#include <cmath>

namespace saga::poly {

double evaluate(const std::vector<double>& c, double t) {
  double r = 0.0;
  for (auto it = c.rbegin(); it != c.rend(); ++it) r = r * t + *it;
  return r;
}

std::vector<double> derivative(const std::vector<double>& c) {
  if (c.size() <= 1) return {0.0};
  std::vector<double> d(c.size() - 1);
  for (size_t m = 1; m < c.size(); ++m) d[m - 1] = static_cast<double>(m) * c[m];
  return d;
}

std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.empty() || b.empty()) return {};
  std::vector<double> r(a.size() + b.size() - 1, 0.0);
  for (size_t i = 0; i < a.size(); ++i)
    for (size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}

std::vector<double> add(const std::vector<double>& a, const std::vector<double>& b) {
  std::vector<double> r(std::max(a.size(), b.size()), 0.0);
  for (size_t i = 0; i < a.size(); ++i) r[i] += a[i];
  for (size_t i = 0; i < b.size(); ++i) r[i] += b[i];
  return r;
}

double integrate(const std::vector<double>& c, double T) {
  double r = 0.0, tp = T;
  for (size_t m = 0; m < c.size(); ++m, tp *= T) r += c[m] * tp / static_cast<double>(m + 1);
  return r;
}

namespace {

// Bisection on [a, b] where c(a) and c(b) have opposite signs (or one is zero).
double bisect(const std::vector<double>& c, double a, double b) {
  double fa = evaluate(c, a);
  for (int it = 0; it < 200; ++it) {
    const double m = 0.5 * (a + b);
    if (m <= a || m >= b) break;
    const double fm = evaluate(c, m);
    if (fm == 0.0) return m;
    if ((fm < 0) == (fa < 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

std::vector<double> trimmed(std::vector<double> c) {
  while (c.size() > 1 && c.back() == 0.0) c.pop_back();
  return c;
}

}  // namespace

std::vector<double> real_roots_in(const std::vector<double>& coeffs, double lo, double hi) {
  const std::vector<double> c = trimmed(coeffs);
  if (c.size() <= 1) return {};
  if (c.size() == 2) {
    const double r = -c[0] / c[1];
    return (r >= lo && r <= hi) ? std::vector<double>{r} : std::vector<double>{};
  }
  // The roots of c are separated by the roots of c': c is monotone between consecutive
  // critical points, so each such interval holds at most one root.
  std::vector<double> knots = real_roots_in(derivative(c), lo, hi);
  knots.insert(knots.begin(), lo);
  knots.push_back(hi);
  std::vector<double> roots;
  for (size_t k = 0; k + 1 < knots.size(); ++k) {
    const double a = knots[k], b = knots[k + 1];
    const double fa = evaluate(c, a), fb = evaluate(c, b);
    if (fa == 0.0) {
      if (roots.empty() || roots.back() != a) roots.push_back(a);
    } else if ((fa < 0) != (fb < 0) && fb != 0.0) {
      roots.push_back(bisect(c, a, b));
    }
  }
  if (evaluate(c, hi) == 0.0 && (roots.empty() || roots.back() != hi)) roots.push_back(hi);
  return roots;
}

double maximum_on(const std::vector<double>& c, double lo, double hi) {
  double best = std::max(evaluate(c, lo), evaluate(c, hi));
  for (double t : real_roots_in(derivative(c), lo, hi)) best = std::max(best, evaluate(c, t));
  return best;
}

}  // namespace saga::poly
