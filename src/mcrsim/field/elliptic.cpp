#include "mcrsim/field/elliptic.hpp"

#include <cmath>
#include <limits>
#include <numbers>

namespace mcrsim {

double bulirsch_cel(double kc, double p, double a, double b) {
  if (kc == 0.0) return std::numeric_limits<double>::quiet_NaN();
  // The AGM iteration converges quadratically, so stopping at sqrt(eps) leaves full double precision.
  constexpr double tolerance = 1e-10;
  double k = std::abs(kc);
  double pp = p;
  double cc = a;
  double ss = b;
  double em = 1.0;
  if (p > 0.0) {
    pp = std::sqrt(p);
    ss = b / pp;
  } else {
    double f = kc * kc;
    double q = 1.0 - f;
    const double g = 1.0 - pp;
    f -= pp;
    q *= (ss - a * pp);
    pp = std::sqrt(f / g);
    cc = (a - ss) / g;
    ss = -q / (g * g * pp) + cc * pp;
  }
  double f = cc;
  cc += ss / pp;
  double g = k / pp;
  ss = 2.0 * (ss + f * g);
  pp += g;
  g = em;
  em += k;
  double kk = k;
  for (int iteration = 0; iteration < 60 && std::abs(g - k) > g * tolerance; ++iteration) {
    k = 2.0 * std::sqrt(kk);
    kk = k * em;
    f = cc;
    cc += ss / pp;
    g = kk / pp;
    ss = 2.0 * (ss + f * g);
    pp += g;
    g = em;
    em += k;
  }
  return 0.5 * std::numbers::pi * (ss + cc * em) / (em * (em + pp));
}

}  // namespace mcrsim
