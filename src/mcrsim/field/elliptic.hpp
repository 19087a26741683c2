#pragma once
// Bulirsch's general complete elliptic integral
//   cel(kc, p, a, b) = int_0^{pi/2} (a cos^2 t + b sin^2 t) / ((cos^2 t + p sin^2 t) sqrt(cos^2 t + kc^2 sin^2 t)) dt,
// which gives the field of a finite solenoid in one well-conditioned expression (Derby & Olbert, Am. J. Phys. 78,
// 229 (2010)). K, E and Pi are special cases: K = cel(kc,1,1,1), E = cel(kc,1,1,kc^2), Pi(n) = cel(kc,1-n,1,1).
namespace mcrsim {

double bulirsch_cel(double kc, double p, double a, double b);

}  // namespace mcrsim
