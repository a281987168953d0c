#pragma once
// Test reference (not a solver): iterative physical optics to second order (PO-PO) for the
// 90-degree PEC dihedral of CONVENTIONS.md (face A in z = 0, x in [0, a]; face B in x = 0,
// z in [0, a]; both y in [-b/2, b/2]), by brute-force midpoint quadrature. docs/em.md,
// "Bistatic reciprocity".
//
//   J1 = 2 n x H_i on each face (lit: n . r_radar > 0; no GO shadow of one inner face by the
//        other for directions in the open quadrant x > 0, z > 0, which is checked per sample),
//   H(r) = \int J1(r') x R (1 + j k R) e^{-j k R} / (4 pi R^3) dS'  (R = r - r', exact
//        free-space field of an electric surface current, near field included),
//   J2 = 2 n x H on the other face, and every current radiated to the observer:
//        s_pq = (-j k / (2 sqrt(pi))) \int p_p . J(r) / H0 e^{j k r_obs . r} dS.
// The double sum over the two faces is summed point by point; the y coordinates of source and
// field point enter the kernel only through their difference, so the y double sum is regrouped
// by that difference (the same terms, added in another order), which makes the 4-D sum cost
// N_x N_z (2 N_y - 1) kernel evaluations.
//
// | parameter          | unit | default | valid range |
// |--------------------|------|---------|-------------|
// | a, b               | m    | -       | > 0 |
// | freq_hz            | Hz   | -       | > 0 |
// | samples_per_lambda | -    | 16      | >= 8 (sample step <= lambda / 8) |
#include "em/types.h"

namespace tagforge::em::reference {

struct DihedralIpo {
  double a = 0.0, b = 0.0, freq_hz = 0.0;
  int samples_per_lambda = 16;
};

struct IpoAmplitudes {
  Amplitudes single;  // J1 radiated (both faces, exact rectangle integrals)
  Amplitudes dbl;     // J2 radiated (A -> B and B -> A)
  Amplitudes total;   // single + dbl
};

// Transmitter at radar, receiver at observer, both in the open quadrant (x > 0, z > 0);
// throws std::invalid_argument otherwise.
IpoAmplitudes dihedralIpo(const DihedralIpo& p, const Direction& radar, const Direction& observer);

}  // namespace tagforge::em::reference
