// Compiled with the same floating-point flags as the interval code (see cmake/KcontactFlags.cmake).
#include "kcontact/kernel/self_check.hpp"

#include <cfenv>
#include <cfloat>
#include <stdexcept>

#include "kcontact/kernel/interval.hpp"
#include "kcontact/kernel/mpfr_interval.hpp"
#include "kcontact/kernel/rational.hpp"
#include "kcontact/kernel/scalar.hpp"

#if defined(__FAST_MATH__)
#error "kcontact refuses to build with -ffast-math: interval arithmetic needs IEEE semantics"
#endif
#if defined(__FINITE_MATH_ONLY__) && __FINITE_MATH_ONLY__
#error "kcontact refuses to build with -ffinite-math-only"
#endif

namespace kc {

SelfCheckReport run_self_check() {
  SelfCheckReport r;
  auto fail = [&](const std::string& what) {
    r.ok = false;
    r.failures.push_back(what);
  };
  if (FLT_EVAL_METHOD != 0) fail("FLT_EVAL_METHOD != 0: excess precision (x87) breaks interval bounds");
  if (std::fegetround() != FE_TONEAREST) fail("the FPU is not in round-to-nearest mode at start-up");

  // volatile: keep the compiler from folding the checks at compile time.
  volatile double one = 1.0, three = 3.0, tenth = 0.1, fifth = 0.2;
  Interval third = Interval(one) / Interval(three);
  if (!(third.lower() < third.upper())) fail("1/3 is a point interval: outward rounding is not in effect");
  if (!third.contains(Rational(1, 3))) fail("the interval for 1/3 does not contain 1/3");
  Interval s = Interval(tenth) + Interval(fifth);
  if (!s.contains(Rational(tenth) + Rational(fifth))) fail("0.1 + 0.2 is not enclosed");
  Interval p = Interval(tenth) * Interval(three);
  if (!p.contains(Rational(tenth) * Rational(3))) fail("0.1 * 3 is not enclosed");
  Interval neg = Interval(-one) / Interval(three);
  if (!neg.contains(Rational(-1, 3)) || !(neg.lower() < neg.upper())) fail("-1/3 is not enclosed");
  if (std::fegetround() != FE_TONEAREST) fail("interval operations leave the FPU rounding mode changed");

  // FMA contraction: x*x - y with x = 1 + 2^-30, y = 1 + 2^-29 is 0 in IEEE double, 2^-60 with FMA.
  volatile double x = 1.0 + 0x1p-30, y = 1.0 + 0x1p-29;
  double xx = x, yy = y;
  double d = xx * xx - yy;
  if (d != 0.0) fail("floating-point contraction (FMA) is enabled: build with -ffp-contract=off");

  {
    // The fast path used inside Interval::UpwardRounding scopes (the solver's).
    Interval::UpwardRounding up;
    Interval t3 = Interval(one) / Interval(three);
    if (!t3.contains(Rational(1, 3)) || !(t3.lower() < t3.upper())) fail("1/3 is not enclosed inside an UpwardRounding scope");
    Interval n3 = Interval(-one) / Interval(three) - Interval(tenth) * Interval(three);
    if (!n3.contains(Rational(-1, 3) - Rational(tenth) * Rational(3))) fail("-1/3 - 0.1*3 is not enclosed inside an UpwardRounding scope");
  }
  if (std::fegetround() != FE_TONEAREST) fail("an UpwardRounding scope did not restore round-to-nearest");

  Interval z = Interval(one) / Interval(-1.0, 1.0);
  if (z.is_valid()) fail("division by an interval containing zero did not give the invalid state");

  MpfrInterval mthird = MpfrInterval(1) / MpfrInterval(3);
  if (!mthird.contains(Rational(1, 3)) || !(mthird.width() > 0.0) || mthird.width() > 1e-30)
    fail("the MPFI interval for 1/3 is wrong");
  return r;
}

void require_self_check() {
  SelfCheckReport r = run_self_check();
  if (r.ok) return;
  std::string msg = "kcontact self-check failed (certified arithmetic would be wrong):";
  for (const auto& f : r.failures) msg += "\n  - " + f;
  throw std::runtime_error(msg);
}

}  // namespace kc
