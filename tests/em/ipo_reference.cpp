// PO-PO reference for the 90-degree dihedral (formulation in ipo_reference.h).
//
// Grids: face A samples (x_m, y_l, 0), face B samples (0, y_l, z_n), cell centres of
// N_x x N_y (A) and N_z x N_y (B) equal cells, N = ceil(extent * samples_per_lambda / lambda).
// Double bounce A -> B with source (x_m, y_s, 0), field point (0, y_o, z_n), R = (-x_m, D, z_n),
// D = y_o - y_s = d h_y:
//   s_pq = (-j k / sqrt(pi)) dA dB c_pq . V,   c_pq = (p_p x n_B) x j_q,  j_q = 2 n_A x (k_i x e_q),
//   V = sum_{m,n,d} e^{j k (r_i,x x_m + r_o,z z_n)} W(d) e^{j k r_o,y D} g(R) R,
//   g(R) = (1 + j k R) e^{-j k R} / (4 pi R^3),
//   W(d) = sum over the source rows l with l and l + d both on the grid of e^{j k (r_i,y + r_o,y) y_l}
// (p . (n_B x (j x R)) = R . ((p x n_B) x j)). B -> A likewise with the faces' roles swapped:
// R = (x_m, D, -z_n), phase e^{j k (r_i,z z_n + r_o,x x_m)}, c_pq = (p_p x n_A) x j_q with
// j_q = 2 n_B x (k_i x e_q); W and g are the same, so both paths share one kernel loop.
#include "ipo_reference.h"

#include <cmath>
#include <stdexcept>
#include <vector>

namespace tagforge::em::reference {

namespace {
constexpr double kPi = 3.14159265358979323846;

double sinc(double x) { return std::abs(x) < 1e-8 ? 1.0 : std::sin(x) / x; }
// \int_0^L e^{j alpha t} dt
Complex segment(double alpha, double L) { return L * std::polar(1.0, 0.5 * alpha * L) * sinc(0.5 * alpha * L); }
// \int_{-L/2}^{L/2} e^{j alpha t} dt
double centred(double alpha, double L) { return L * sinc(0.5 * alpha * L); }
}  // namespace

IpoAmplitudes dihedralIpo(const DihedralIpo& p, const Direction& radar, const Direction& observer) {
  if (!(p.a > 0) || !(p.b > 0) || !(p.freq_hz > 0) || p.samples_per_lambda < 8)
    throw std::invalid_argument("dihedralIpo: a, b, freq must be > 0 and samples_per_lambda >= 8");
  const Vec3 ri = directionVector(radar), ro = directionVector(observer);
  if (!(ri.x() > 0 && ri.z() > 0 && ro.x() > 0 && ro.z() > 0))
    throw std::invalid_argument("dihedralIpo: radar and observer must lie in the open quadrant x > 0, z > 0");
  const double k = wavenumber(p.freq_hz), lambda = 299792458.0 / p.freq_hz;
  const Vec3 nA(0, 0, 1), nB(1, 0, 0), kInc = -ri;
  const Vec3 eq[2] = {thetaHat(radar), phiHat(radar)};   // transmit V, H
  const Vec3 pp[2] = {thetaHat(observer), phiHat(observer)};  // receive V, H
  auto pol = [](int rx, int tx) {  // Pol index of (receive, transmit)
    return rx == tx ? (rx == 0 ? Pol::VV : Pol::HH) : (rx == 0 ? Pol::VH : Pol::HV);
  };
  const Complex pre(0.0, -k / std::sqrt(kPi));

  IpoAmplitudes out;
  // Single bounce: exact PO integrals of the two lit rectangles.
  const Vec3 Q = k * (ri + ro);
  const Complex IA = segment(Q.x(), p.a) * centred(Q.y(), p.b);
  const Complex IB = segment(Q.z(), p.a) * centred(Q.y(), p.b);
  for (int rx = 0; rx < 2; ++rx)
    for (int tx = 0; tx < 2; ++tx) {
      const double fA = pp[rx].dot(nA.cross(kInc.cross(eq[tx])));
      const double fB = pp[rx].dot(nB.cross(kInc.cross(eq[tx])));
      out.single[pol(rx, tx)] = pre * (fA * IA + fB * IB);
    }

  const int nx = static_cast<int>(std::ceil(p.a * p.samples_per_lambda / lambda - 1e-9));
  const int ny = static_cast<int>(std::ceil(p.b * p.samples_per_lambda / lambda - 1e-9));
  const double hx = p.a / nx, hy = p.b / ny;
  auto xs = [&](int m) { return (m + 0.5) * hx; };  // x on A, z on B
  auto ys = [&](int l) { return -0.5 * p.b + (l + 0.5) * hy; };
  // GO shadow of each face's samples by the other face, toward the radar (none in the open
  // quadrant: the regrouped y sum assumes every sample is lit, so check rather than assume).
  for (int m = 0; m < nx; ++m)
    for (int l = 0; l < ny; ++l) {
      const double tA = -xs(m) / ri.x();  // A sample -> plane x = 0 of face B
      const double tB = -xs(m) / ri.z();  // B sample -> plane z = 0 of face A
      const bool shA = tA > 0 && std::abs(ys(l) + tA * ri.y()) <= 0.5 * p.b && tA * ri.z() >= 0 && tA * ri.z() <= p.a;
      const bool shB = tB > 0 && std::abs(ys(l) + tB * ri.y()) <= 0.5 * p.b && tB * ri.x() >= 0 && tB * ri.x() <= p.a;
      if (shA || shB) throw std::invalid_argument("dihedralIpo: a sample is shadowed (outside the reference's domain)");
    }
  // W(d) e^{j k r_o,y D} for d = -(ny-1) .. ny-1.
  std::vector<Complex> wp(2 * ny - 1);
  const double ky = k * (ri.y() + ro.y());
  for (int d = -(ny - 1); d <= ny - 1; ++d) {
    Complex w(0, 0);
    for (int l = std::max(0, -d); l < std::min(ny, ny - d); ++l) w += std::polar(1.0, ky * ys(l));
    wp[d + ny - 1] = w * std::polar(1.0, k * ro.y() * d * hy);
  }
  // The inner sum over d depends on (x, z) only through x^2 + z^2, and its terms for d and -d
  // share R: each (m, n >= m) pair is summed once and used for (x, z) and (z, x), and d, -d
  // together (the same terms, regrouped).
  CVec3 VAB = CVec3::Zero(), VBA = CVec3::Zero();
  for (int m = 0; m < nx; ++m) {
    for (int n = m; n < nx; ++n) {
      const double rho2 = xs(m) * xs(m) + xs(n) * xs(n);
      Complex s0(0, 0), sy(0, 0);
      for (int d = 0; d <= ny - 1; ++d) {
        const double D = d * hy, R = std::sqrt(rho2 + D * D);
        const Complex g = Complex(1.0, k * R) * std::polar(1.0 / (4 * kPi * R * R * R), -k * R);
        const Complex wPlus = wp[ny - 1 + d], wMinus = wp[ny - 1 - d];
        if (d == 0) {
          s0 += wPlus * g;
        } else {
          s0 += (wPlus + wMinus) * g;
          sy += (wPlus - wMinus) * (g * D);
        }
      }
      for (int swap = 0; swap < (n == m ? 1 : 2); ++swap) {
        const double x = swap ? xs(n) : xs(m), z = swap ? xs(m) : xs(n);
        const Complex eAB = std::polar(1.0, k * (ri.x() * x + ro.z() * z));
        const Complex eBA = std::polar(1.0, k * (ri.z() * z + ro.x() * x));
        VAB += eAB * CVec3(-x * s0, sy, z * s0);
        VBA += eBA * CVec3(x * s0, sy, -z * s0);
      }
    }
  }
  const double dAdB = (hx * hy) * (hx * hy);
  for (int rx = 0; rx < 2; ++rx)
    for (int tx = 0; tx < 2; ++tx) {
      const Vec3 jA = 2.0 * nA.cross(kInc.cross(eq[tx])), jB = 2.0 * nB.cross(kInc.cross(eq[tx]));
      const Vec3 cAB = pp[rx].cross(nB).cross(jA), cBA = pp[rx].cross(nA).cross(jB);
      const Complex v = cAB.cast<Complex>().dot(VAB) + cBA.cast<Complex>().dot(VBA);  // dot() conjugates the left: real here
      out.dbl[pol(rx, tx)] = pre * dAdB * v;
    }
  for (int i = 0; i < 4; ++i) out.total.s[i] = out.single.s[i] + out.dbl.s[i];
  return out;
}

}  // namespace tagforge::em::reference
