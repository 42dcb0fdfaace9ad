#include "kcontact/app/solve_command.hpp"

#include <ostream>

#include "kcontact/app/system_io.hpp"

namespace kc {

namespace {

template <Scalar T>
SolveResult solve_as(const PolySystem<Rational>& sys, const SolverOptions& o) {
  if constexpr (std::same_as<T, Rational>) {
    return solve_zero_dim(sys, o);
  } else {
    return solve_zero_dim(sys.cast<T>(), o);
  }
}

}  // namespace

int run_solve_command(const SolveCommandOptions& opt, std::ostream& out, std::ostream& err) {
  PolySystem<Rational> sys;
  try {
    sys = read_system(opt.path);
  } catch (const SceneError& e) {
    err << e.what() << "\n";
    return 1;
  }
  if (sys.equations.size() + 1 == sys.box.size()) {
    err << opt.path << ": equations: " << sys.equations.size() << " equations in " << sys.box.size()
        << " unknowns describe curves; the curve solver is not available yet (only square systems are solved)\n";
    return 1;
  }
  SolveResult r;
  try {
    if (opt.kernel == "float") {
      r = solve_as<double>(sys, opt.solver);
    } else if (opt.kernel == "interval") {
      r = solve_as<Interval>(sys, opt.solver);
    } else if (opt.kernel == "mpfr") {
      const long old = MpfrInterval::default_precision();
      MpfrInterval::set_default_precision(opt.mpfr_bits);
      r = solve_as<MpfrInterval>(sys, opt.solver);
      MpfrInterval::set_default_precision(old);
    } else if (opt.kernel == "exact") {
      r = solve_as<Rational>(sys, opt.solver);
    } else {
      err << "unknown kernel \"" << opt.kernel << "\" (expected float, interval, mpfr or exact)\n";
      return 2;
    }
  } catch (const DomainError& e) {
    err << opt.path << ": " << e.what() << "\n";
    return 1;
  }
  out << (opt.json ? roots_to_json(sys, r, opt.kernel) : roots_to_text(sys, r, opt.kernel));
  return 0;
}

}  // namespace kc
