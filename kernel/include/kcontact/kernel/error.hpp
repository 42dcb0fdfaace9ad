#pragma once
#include <stdexcept>
#include <string>

namespace kc {

/// Thrown for a precondition a caller can violate with valid-looking data: exact division by
/// zero, a polynomial that is not divisible by a variable, axes whose domains disagree.
class DomainError : public std::domain_error {
 public:
  explicit DomainError(const std::string& what) : std::domain_error(what) {}
};

}  // namespace kc
