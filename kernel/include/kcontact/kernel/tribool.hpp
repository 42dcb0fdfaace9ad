#pragma once
// Three-valued answers (like CGAL's Uncertain<bool> or FLINT's truth_t): a test on an
// interval is True only when it holds for every point of the interval, False only when it
// fails for every point, and Unknown otherwise. Never collapse Unknown to a bool silently.
#include <cstdint>

namespace kc {

enum class Tribool : std::int8_t { False = 0, True = 1, Unknown = 2 };

constexpr Tribool to_tribool(bool b) { return b ? Tribool::True : Tribool::False; }
constexpr bool certainly(Tribool t) { return t == Tribool::True; }
constexpr bool possibly(Tribool t) { return t != Tribool::False; }
constexpr Tribool operator!(Tribool t) {
  return t == Tribool::Unknown ? t : (t == Tribool::True ? Tribool::False : Tribool::True);
}
constexpr Tribool operator&&(Tribool a, Tribool b) {
  if (a == Tribool::False || b == Tribool::False) return Tribool::False;
  if (a == Tribool::True && b == Tribool::True) return Tribool::True;
  return Tribool::Unknown;
}
constexpr Tribool operator||(Tribool a, Tribool b) { return !(!a && !b); }
constexpr const char* to_string(Tribool t) {
  return t == Tribool::True ? "true" : (t == Tribool::False ? "false" : "unknown");
}

/// A certified sign: Positive/Negative/Zero hold for every point of the argument;
/// Unknown means the enclosure straddles (or touches) zero without being exactly zero.
enum class Sign3 : std::int8_t { Negative = -1, Zero = 0, Positive = 1, Unknown = 2 };

constexpr const char* to_string(Sign3 s) {
  switch (s) {
    case Sign3::Negative: return "negative";
    case Sign3::Zero: return "zero";
    case Sign3::Positive: return "positive";
    default: return "unknown";
  }
}

}  // namespace kc
