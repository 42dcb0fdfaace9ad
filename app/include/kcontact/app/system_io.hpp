#pragma once
// `kcontact-system/1` input and `kcontact-roots/1` output (DESIGN.md section 8; contracts).
#include <string>

#include "kcontact/app/scene.hpp"  // SceneError: "FILE: JSON.PATH: problem"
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

}  // namespace kc
