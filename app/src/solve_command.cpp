#include "kcontact/app/solve_command.hpp"

#include <cstdio>
#include <fstream>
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

template <Scalar T>
CurveSolveResult solve_as(const PolySystem<Rational>& sys, const CurveSolverOptions& o) {
  if constexpr (std::same_as<T, Rational>) {
    return solve_curve(sys, o);
  } else {
    return solve_curve(sys.cast<T>(), o);
  }
}

/// Restores the mpfr kernel's default precision when the solve ends (also by an exception).
struct MpfrPrecisionScope {
  long old;
  explicit MpfrPrecisionScope(long bits) : old(MpfrInterval::default_precision()) {
    MpfrInterval::set_default_precision(bits);
  }
  ~MpfrPrecisionScope() { MpfrInterval::set_default_precision(old); }
  MpfrPrecisionScope(const MpfrPrecisionScope&) = delete;
  MpfrPrecisionScope& operator=(const MpfrPrecisionScope&) = delete;
};

/// Runs `solve.template operator()<T>()` for the kernel named `opt.kernel` (already checked).
template <class Result, class Solve>
void dispatch(const SolveCommandOptions& opt, Result& r, Solve&& solve) {
  if (opt.kernel == "float") {
    r = solve.template operator()<double>();
  } else if (opt.kernel == "interval") {
    r = solve.template operator()<Interval>();
  } else if (opt.kernel == "mpfr") {
    MpfrPrecisionScope scope(opt.mpfr_bits);
    r = solve.template operator()<MpfrInterval>();
  } else {
    r = solve.template operator()<Rational>();
  }
}

bool write_text(std::ofstream& f, const std::string& text) {
  f << text;
  f.close();
  return static_cast<bool>(f);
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
  if (opt.kernel != "float" && opt.kernel != "interval" && opt.kernel != "mpfr" && opt.kernel != "exact") {
    err << "unknown kernel \"" << opt.kernel << "\" (expected float, interval, mpfr or exact)\n";
    return 2;
  }
  const bool curve = sys.equations.size() + 1 == sys.box.size();
  if (!curve && !opt.certificate_path.empty()) {
    err << opt.path << ": --certificate: only curve systems (one unknown more than equations) write a certificate\n";
    return 2;
  }
  // Opened before the solve, so that a path that cannot be written fails at once.
  std::ofstream certificate;
  if (!opt.certificate_path.empty()) {
    certificate.open(opt.certificate_path, std::ios::binary | std::ios::trunc);
    if (!certificate) {
      err << "kcontact: cannot write the certificate " << opt.certificate_path << "\n";
      return 1;
    }
  }
  try {
    if (curve) {
      CurveSolverOptions co = opt.curve;
      co.keep_certificate = !opt.certificate_path.empty();
      CurveSolveResult r;
      dispatch(opt, r, [&]<Scalar T>() { return solve_as<T>(sys, co); });
      if (!opt.certificate_path.empty() && !write_text(certificate, certificate_to_json(sys, r))) {
        err << "kcontact: cannot write the certificate " << opt.certificate_path << "\n";
        return 1;
      }
      out << (opt.json ? curves_to_json(sys, r, opt.kernel) : curves_to_text(sys, r, opt.kernel));
      return 0;
    }
    SolveResult r;
    dispatch(opt, r, [&]<Scalar T>() { return solve_as<T>(sys, opt.solver); });
    out << (opt.json ? roots_to_json(sys, r, opt.kernel) : roots_to_text(sys, r, opt.kernel));
  } catch (const DomainError& e) {
    err << opt.path << ": " << e.what() << "\n";
    if (certificate.is_open()) {
      certificate.close();
      std::remove(opt.certificate_path.c_str());  // no empty certificate left behind
    }
    return 1;
  }
  return 0;
}

}  // namespace kc
