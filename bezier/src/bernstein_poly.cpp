// Explicit instantiation of BernsteinPoly for double; bernstein_poly_<kernel>.cpp do the other
// three kernels, one per translation unit so that they compile in parallel (the definitions live
// in bernstein_poly_impl.hpp so that only these files and code needing another kernel compile them).
#include "kcontact/bezier/bernstein_poly_impl.hpp"

namespace kc {

template class BernsteinPoly<double>;

}  // namespace kc
