#pragma once
// `kcontact-system/1` input, `kcontact-roots/1` and `kcontact-curves/1` output (DESIGN.md section 8;
// contracts), and the draft curve certificate file.
#include <string>

#include "kcontact/app/scene.hpp"  // SceneError: "FILE: JSON.PATH: problem"
#include "kcontact/solver/curve_solver.hpp"
#include "kcontact/solver/poly_system.hpp"
#include "kcontact/solver/zero_dim_solver.hpp"

namespace kc {

/// Parses a system exactly (coefficients and bounds are exact rationals or decimals, read
/// exactly). Throws SceneError naming the file and JSON path on bad input: malformed JSON,
/// missing fields, unknown variable names, non-rational coefficients, empty intervals, more
/// equations than unknowns, fewer than (unknowns - 1).
PolySystem<Rational> parse_system(const std::string& text, const std::string& name);
PolySystem<Rational> read_system(const std::string& path);

/// `kcontact-roots/1` as JSON text (pretty when `pretty`).
std::string roots_to_json(const PolySystem<Rational>& sys, const SolveResult& result, const std::string& kernel,
                          bool pretty = true);
/// A short human-readable report of the same.
std::string roots_to_text(const PolySystem<Rational>& sys, const SolveResult& result, const std::string& kernel);

/// `kcontact-curves/1` as JSON text (pretty when `pretty`). Doubles are JSON numbers that read back
/// to the same double. Nothing is labelled certified unless `result.certified_kernel`.
std::string curves_to_json(const PolySystem<Rational>& sys, const CurveSolveResult& result, const std::string& kernel,
                           bool pretty = true);
/// A short human-readable report of the same.
std::string curves_to_text(const PolySystem<Rational>& sys, const CurveSolveResult& result, const std::string& kernel);

/// The subdivision tree behind a curve solve (`kcontact-curve-certificate/0`, a draft): node boxes
/// and split planes as exact rational strings, each leaf's reason, the boundary points.
std::string certificate_to_json(const PolySystem<Rational>& sys, const CurveSolveResult& result, bool pretty = true);

}  // namespace kc
