// Explicit instantiations of BernsteinPoly for the four kernels (the definitions live in
// bernstein_poly_impl.hpp so that only this file and code needing another kernel compile them).
#include "kcontact/bezier/bernstein_poly_impl.hpp"

namespace kc {

template class BernsteinPoly<double>;
template class BernsteinPoly<Interval>;
template class BernsteinPoly<MpfrInterval>;
template class BernsteinPoly<Rational>;

}  // namespace kc
