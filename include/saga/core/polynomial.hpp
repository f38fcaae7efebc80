#pragma once
// Small dense polynomial helpers. Coefficients are in increasing powers everywhere: c0 + c1 t + ...
#include <vector>

namespace saga::poly {

double evaluate(const std::vector<double>& c, double t);
std::vector<double> derivative(const std::vector<double>& c);
std::vector<double> multiply(const std::vector<double>& a, const std::vector<double>& b);
std::vector<double> add(const std::vector<double>& a, const std::vector<double>& b);
// Exact integral of c(t) over [0, T].
double integrate(const std::vector<double>& c, double T);
// Real roots of c inside [lo, hi], found by isolating sign changes between the roots of the
// derivative (recursively) and bisection to full double precision. Robust for low degrees.
std::vector<double> real_roots_in(const std::vector<double>& c, double lo, double hi);
// Maximum of c over [lo, hi] (at a critical point or an end).
double maximum_on(const std::vector<double>& c, double lo, double hi);

}  // namespace saga::poly
