#include "multipole.h"

#include <array>
#include <vector>

namespace pkddem {

namespace {

struct Tables {
  std::array<Monomial, kMultipoleSize> monomial{};
  int index[5][5][5]{};    // [a][b][c], -1 when a + b + c > 4
  Tables()
  {
    for (auto &p : index)
      for (auto &q : p)
        for (int &r : q) r = -1;
    int i = 0;
    for (int n = 0; n <= kMultipoleMaxOrder; n++)
      for (int a = n; a >= 0; a--)
        for (int b = n - a; b >= 0; b--) {
          monomial[i] = {a, b, n - a - b};
          index[a][b][n - a - b] = i++;
        }
  }
};

const Tables &tables()
{
  static const Tables t;
  return t;
}

constexpr double kFactorial[] = {1, 1, 2, 6, 24, 120, 720, 5040, 40320};

// (k)!! for odd k >= -1; (-1)!! = 1
double double_factorial(int k)
{
  double f = 1.0;
  for (; k > 1; k -= 2) f *= k;
  return f;
}

double binomial(int n, int k) { return kFactorial[n] / (kFactorial[k] * kFactorial[n - k]); }

// Monomials y^alpha for all 35 layout entries.
void monomials(const Vec3 &y, double *mono)
{
  double px[5], py[5], pz[5];
  px[0] = py[0] = pz[0] = 1.0;
  for (int k = 1; k < 5; k++) {
    px[k] = px[k - 1] * y.x;
    py[k] = py[k - 1] * y.y;
    pz[k] = pz[k - 1] * y.z;
  }
  const Tables &t = tables();
  for (int i = 0; i < kMultipoleSize; i++) {
    const Monomial &e = t.monomial[i];
    mono[i] = px[e.a] * py[e.b] * pz[e.c];
  }
}

// Polynomials here are 35-coefficient arrays over the layout's monomials (degree <= 4).
void laplacian(const double *p, double *out)
{
  const Tables &t = tables();
  for (int i = 0; i < kMultipoleSize; i++) out[i] = 0.0;
  for (int i = 0; i < kMultipoleSize; i++) {
    const Monomial &e = t.monomial[i];
    if (e.a >= 2) out[t.index[e.a - 2][e.b][e.c]] += e.a * (e.a - 1) * p[i];
    if (e.b >= 2) out[t.index[e.a][e.b - 2][e.c]] += e.b * (e.b - 1) * p[i];
    if (e.c >= 2) out[t.index[e.a][e.b][e.c - 2]] += e.c * (e.c - 1) * p[i];
  }
}

// out = |y|^2 p; p's degree must be <= 2 (the result stays in the layout).
void times_r2(const double *p, double *out)
{
  const Tables &t = tables();
  for (int i = 0; i < kMultipoleSize; i++) out[i] = 0.0;
  for (int i = 0; i < multipole_size(2); i++) {
    const Monomial &e = t.monomial[i];
    out[t.index[e.a + 2][e.b][e.c]] += p[i];
    out[t.index[e.a][e.b + 2][e.c]] += p[i];
    out[t.index[e.a][e.b][e.c + 2]] += p[i];
  }
}

// The degree-n part of M . y^n: multinomial(n; a, b, c) M_abc on degree n, zero elsewhere.
void moment_polynomial(const double *mom, int n, double *p)
{
  const Tables &t = tables();
  for (int i = 0; i < kMultipoleSize; i++) p[i] = 0.0;
  for (int i = multipole_offset(n); i < multipole_offset(n + 1); i++) {
    const Monomial &e = t.monomial[i];
    p[i] = kFactorial[n] / (kFactorial[e.a] * kFactorial[e.b] * kFactorial[e.c]) * mom[i];
  }
}

}    // namespace

Monomial multipole_monomial(int i) { return tables().monomial[i]; }
int multipole_index(int a, int b, int c) { return tables().index[a][b][c]; }

void multipole_add_point(double *mom, int order, const Vec3 &d, double mass)
{
  double mono[kMultipoleSize];
  monomials(d, mono);
  const int size = multipole_size(order);
  for (int i = 0; i < size; i++) mom[i] += mass * mono[i];
}

namespace {

// multipole_shift_add and multipole_field are linear in the moments: their coefficients are
// tabulated once (from the generic formulas below) as sparse lists of terms ordered by the
// output entry, so a cell costs a few hundred multiply-adds.
struct ShiftTerm {
  int in, power;    // moment entry and shift monomial entry
  double coef;      // binomial product
};
struct LinearTerm {
  int in;
  double coef;
};
struct FastTables {
  std::vector<ShiftTerm> shift;
  int shift_end[kMultipoleSize + 1]{};    // terms of output o: [shift_end[o], shift_end[o + 1])
  std::vector<LinearTerm> field;
  int field_end[kMultipoleSize + 1]{};
};

void field_generic(const double *mom, int order, double *field);

const FastTables &fast_tables()
{
  static const FastTables f = [] {
    FastTables t;
    const Tables &tab = tables();
    for (int o = 0; o < kMultipoleSize; o++) {
      t.shift_end[o] = static_cast<int>(t.shift.size());
      const Monomial &e = tab.monomial[o];
      for (int i = 0; i <= e.a; i++)
        for (int j = 0; j <= e.b; j++)
          for (int k = 0; k <= e.c; k++)
            t.shift.push_back({tab.index[i][j][k], tab.index[e.a - i][e.b - j][e.c - k],
                               binomial(e.a, i) * binomial(e.b, j) * binomial(e.c, k)});
    }
    t.shift_end[kMultipoleSize] = static_cast<int>(t.shift.size());
    // field = A mom, A block-diagonal by degree: column i is the field of the unit moment i
    double a[kMultipoleSize][kMultipoleSize];    // a[i][o]
    for (int i = 0; i < kMultipoleSize; i++) {
      double unit[kMultipoleSize] = {};
      unit[i] = 1.0;
      field_generic(unit, kMultipoleMaxOrder, a[i]);
    }
    for (int o = 0; o < kMultipoleSize; o++) {
      t.field_end[o] = static_cast<int>(t.field.size());
      for (int i = 0; i < kMultipoleSize; i++)
        if (a[i][o] != 0.0) t.field.push_back({i, a[i][o]});
    }
    t.field_end[kMultipoleSize] = static_cast<int>(t.field.size());
    return t;
  }();
  return f;
}

}    // namespace

void multipole_shift_add(const double *mom, int order, const Vec3 &shift, double *out)
{
  const FastTables &t = fast_tables();
  double s[kMultipoleSize];
  monomials(shift, s);
  const int size = multipole_size(order);
  for (int o = 0; o < size; o++) {
    double sum = 0.0;
    for (int q = t.shift_end[o]; q < t.shift_end[o + 1]; q++) {
      const ShiftTerm &term = t.shift[q];
      sum += term.coef * s[term.power] * mom[term.in];
    }
    out[o] += sum;
  }
}

void multipole_field(const double *mom, int order, double *field)
{
  const FastTables &t = fast_tables();
  const int size = multipole_size(order);
  for (int o = 0; o < size; o++) {
    double sum = 0.0;
    for (int q = t.field_end[o]; q < t.field_end[o + 1]; q++)
      sum += t.field[q].coef * mom[t.field[q].in];
    field[o] = sum;
  }
  for (int o = size; o < kMultipoleSize; o++) field[o] = 0.0;
}

namespace {

void field_generic(const double *mom, int order, double *field)
{
  for (int i = 0; i < kMultipoleSize; i++) field[i] = 0.0;
  double p[kMultipoleSize], lap[kMultipoleSize], lap2[kMultipoleSize], tmp[kMultipoleSize],
      tmp2[kMultipoleSize];
  for (int n = 0; n <= order; n++) {
    // harmonic projection of p_n = M . y^n: sum_j (-1)^j (2n-2j-1)!! / ((2n-1)!! (2j)!!)
    // r^2j Lap^j p_n, times the Taylor factor (2n-1)!!/n!
    moment_polynomial(mom, n, p);
    const double c0 = double_factorial(2 * n - 1) / kFactorial[n];
    for (int i = multipole_offset(n); i < multipole_offset(n + 1); i++) field[i] += c0 * p[i];
    if (n >= 2) {
      laplacian(p, lap);
      times_r2(lap, tmp);
      const double c1 = -double_factorial(2 * n - 3) / (2.0 * kFactorial[n]);
      for (int i = 0; i < kMultipoleSize; i++) field[i] += c1 * tmp[i];
    }
    if (n >= 4) {
      laplacian(lap, lap2);
      times_r2(lap2, tmp);
      times_r2(tmp, tmp2);
      const double c2 = double_factorial(2 * n - 5) / (8.0 * kFactorial[n]);
      for (int i = 0; i < kMultipoleSize; i++) field[i] += c2 * tmp2[i];
    }
  }
}

}    // namespace

void multipole_evaluate(const double *field, int order, const Vec3 &r, double &pot, Vec3 &acc)
{
  const Tables &t = tables();
  double mono[kMultipoleSize];
  monomials(r, mono);
  const double r2 = norm2(r);
  const double inv_r2 = 1.0 / r2;
  double inv_rn = 1.0 / std::sqrt(r2);    // 1 / r^(2n+1)
  for (int n = 0; n <= order; n++) {
    double s = 0.0;
    Vec3 g{};
    for (int i = multipole_offset(n); i < multipole_offset(n + 1); i++) {
      const Monomial &e = t.monomial[i];
      s += field[i] * mono[i];
      if (e.a) g.x += e.a * field[i] * mono[t.index[e.a - 1][e.b][e.c]];
      if (e.b) g.y += e.b * field[i] * mono[t.index[e.a][e.b - 1][e.c]];
      if (e.c) g.z += e.c * field[i] * mono[t.index[e.a][e.b][e.c - 1]];
    }
    pot -= s * inv_rn;
    acc += inv_rn * g - ((2 * n + 1) * s * inv_rn * inv_r2) * r;
    inv_rn *= inv_r2;
  }
}

void multipole_radial_q(const double *mom, int order, double *q)
{
  for (int i = 0; i < 5 * kMultipoleSize; i++) q[i] = 0.0;
  double p[kMultipoleSize], lap[kMultipoleSize], lap2[kMultipoleSize];
  for (int n = 0; n <= order; n++) {
    // M^(n) . d^n g = sum_s Lap^s p_n g_{n-s} / (2^s s!), with the Taylor sign and 1/n!
    moment_polynomial(mom, n, p);
    const double sign = (n % 2) ? -1.0 : 1.0;
    for (int i = 0; i < kMultipoleSize; i++) q[n * kMultipoleSize + i] += sign / kFactorial[n] * p[i];
    if (n >= 2) {
      laplacian(p, lap);
      for (int i = 0; i < kMultipoleSize; i++)
        q[(n - 1) * kMultipoleSize + i] += sign / (kFactorial[n] * 2.0) * lap[i];
    }
    if (n >= 4) {
      laplacian(lap, lap2);
      for (int i = 0; i < kMultipoleSize; i++)
        q[(n - 2) * kMultipoleSize + i] += sign / (kFactorial[n] * 8.0) * lap2[i];
    }
  }
}

double polynomial_value(const double *coeff, const Vec3 &y, Vec3 *grad)
{
  const Tables &t = tables();
  double mono[kMultipoleSize];
  monomials(y, mono);
  double s = 0.0;
  Vec3 g{};
  for (int i = 0; i < kMultipoleSize; i++) {
    if (coeff[i] == 0.0) continue;
    const Monomial &e = t.monomial[i];
    s += coeff[i] * mono[i];
    if (e.a) g.x += e.a * coeff[i] * mono[t.index[e.a - 1][e.b][e.c]];
    if (e.b) g.y += e.b * coeff[i] * mono[t.index[e.a][e.b - 1][e.c]];
    if (e.c) g.z += e.c * coeff[i] * mono[t.index[e.a][e.b][e.c - 1]];
  }
  if (grad) *grad = g;
  return s;
}

}    // namespace pkddem
