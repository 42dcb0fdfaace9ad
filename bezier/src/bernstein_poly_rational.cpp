// Explicit instantiation of BernsteinPoly for Rational (one kernel per translation unit, so that
// the four compile in parallel; the definitions live in bernstein_poly_impl.hpp).
#include "kcontact/bezier/bernstein_poly_impl.hpp"

namespace kc {

template class BernsteinPoly<Rational>;

}  // namespace kc
