// Scene reader / writer for `kcontact-scene/1` (see scene.hpp for the list of checks).
#include "kcontact/app/scene.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <fstream>
#include <functional>
#include <limits>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <string_view>
#include <utility>

#include "kcontact/bezier/bernstein_poly.hpp"
#include "kcontact/kernel/interval.hpp"

namespace kc {

SceneError::SceneError(std::string file, std::string json_path, std::string message)
    : std::runtime_error(file + ": " + (json_path.empty() ? std::string("$") : json_path) + ": " + message),
      file_(std::move(file)),
      path_(json_path.empty() ? std::string("$") : std::move(json_path)),
      message_(std::move(message)) {}

const char* to_string(RobotKind k) {
  switch (k) {
    case RobotKind::ParametricBlend: return "parametric-blend";
    case RobotKind::ParametricSurface: return "parametric-surface";
    case RobotKind::ImplicitBlend: return "implicit-blend";
    case RobotKind::ImplicitVolume: return "implicit-volume";
  }
  return "?";
}

namespace {

double ipow(double x, int e) {
  double r = 1;
  for (int k = 0; k < e; ++k) r *= x;
  return r;
}
Rational ipow(const Rational& x, int e) {
  Rational r(1);
  for (int k = 0; k < e; ++k) r *= x;
  return r;
}

}  // namespace

double ImplicitPoly2::evaluate(double x, double y) const {
  double s = 0;
  for (const Term& m : terms) s += m.c.to_double() * ipow(x, m.i) * ipow(y, m.j);
  return s;
}
Rational ImplicitPoly2::evaluate_exact(const Rational& x, const Rational& y) const {
  Rational s(0);
  for (const Term& m : terms) s += m.c * ipow(x, m.i) * ipow(y, m.j);
  return s;
}
double ImplicitPoly3::evaluate(double x, double y, double t) const {
  double s = 0;
  for (const Term& m : terms) s += m.c.to_double() * ipow(x, m.i) * ipow(y, m.j) * ipow(t, m.k);
  return s;
}
Rational ImplicitPoly3::evaluate_exact(const Rational& x, const Rational& y, const Rational& t) const {
  Rational s(0);
  for (const Term& m : terms) s += m.c * ipow(x, m.i) * ipow(y, m.j) * ipow(t, m.k);
  return s;
}

Rational t_star_exact_at(const Robot& robot, std::size_t i) {
  if (robot.t_star_exact.size() == robot.t_star.size()) return robot.t_star_exact.at(i);
  return Rational(robot.t_star.at(i));
}

double implicit_value(const Robot& robot, double x, double y, double t) {
  if (robot.kind == RobotKind::ImplicitBlend) {
    if (robot.polys.size() != 2) throw DomainError("implicit-blend robot needs two polynomials");
    return (1 - t) * robot.polys[0].evaluate(x, y) + t * robot.polys[1].evaluate(x, y);
  }
  if (robot.kind == RobotKind::ImplicitVolume) return robot.poly.evaluate(x, y, t);
  throw DomainError("implicit_value: not an implicit robot");
}

Rational implicit_value_exact(const Robot& robot, const Rational& x, const Rational& y, const Rational& t) {
  if (robot.kind == RobotKind::ImplicitBlend) {
    if (robot.polys.size() != 2) throw DomainError("implicit-blend robot needs two polynomials");
    return (Rational(1) - t) * robot.polys[0].evaluate_exact(x, y) + t * robot.polys[1].evaluate_exact(x, y);
  }
  if (robot.kind == RobotKind::ImplicitVolume) return robot.poly.evaluate_exact(x, y, t);
  throw DomainError("implicit_value_exact: not an implicit robot");
}

std::vector<SliceTerm> implicit_slice(const Robot& robot, double t) {
  std::map<std::pair<int, int>, double> c;
  if (robot.kind == RobotKind::ImplicitBlend) {
    for (std::size_t p = 0; p < robot.polys.size() && p < 2; ++p)
      for (const auto& m : robot.polys[p].terms) c[{m.i, m.j}] += m.c.to_double() * (p == 0 ? 1 - t : t);
  } else if (robot.kind == RobotKind::ImplicitVolume) {
    for (const auto& m : robot.poly.terms) c[{m.i, m.j}] += m.c.to_double() * ipow(t, m.k);
  } else {
    throw DomainError("implicit_slice: not an implicit robot");
  }
  std::vector<SliceTerm> out;
  for (const auto& [e, v] : c) out.push_back({e.first, e.second, v});
  return out;
}

ImplicitRobotSlice implicit_slice_exact(const Robot& robot, const Rational& t) {
  std::map<std::pair<int, int>, Rational> c;
  if (robot.kind == RobotKind::ImplicitBlend) {
    for (std::size_t p = 0; p < robot.polys.size() && p < 2; ++p)
      for (const auto& m : robot.polys[p].terms) c[{m.i, m.j}] += m.c * (p == 0 ? Rational(1) - t : t);
  } else if (robot.kind == RobotKind::ImplicitVolume) {
    for (const auto& m : robot.poly.terms) c[{m.i, m.j}] += m.c * ipow(t, m.k);
  } else {
    throw DomainError("implicit_slice_exact: not an implicit robot");
  }
  ImplicitRobotSlice out;
  for (const auto& [e, v] : c)
    if (!v.is_zero()) out.terms.push_back({e.first, e.second, v});
  out.box = robot.box;
  return out;
}

std::vector<double> implicit_slice_grid(const std::vector<SliceTerm>& slice, const std::array<double, 4>& box, int n) {
  const auto m = static_cast<std::size_t>(std::max(n, 1)) + 1;
  int max_i = 0, max_j = 0;
  for (const auto& t : slice) max_i = std::max(max_i, t.i), max_j = std::max(max_j, t.j);
  // pow[k][e] = coordinate_k ^ e
  auto table = [&](double lo, double hi, int max_e) {
    std::vector<std::vector<double>> tab(m, std::vector<double>(static_cast<std::size_t>(max_e) + 1, 1.0));
    for (std::size_t k = 0; k < m; ++k) {
      const double x = lo + (hi - lo) * static_cast<double>(k) / static_cast<double>(m - 1);
      for (std::size_t e = 1; e < tab[k].size(); ++e) tab[k][e] = tab[k][e - 1] * x;
    }
    return tab;
  };
  const auto xp = table(box[0], box[2], max_i), yp = table(box[1], box[3], max_j);
  std::vector<double> v(m * m, 0.0);
  for (std::size_t b = 0; b < m; ++b)
    for (std::size_t a = 0; a < m; ++a) {
      double s = 0;
      for (const auto& t : slice) s += t.c * xp[a][static_cast<std::size_t>(t.i)] * yp[b][static_cast<std::size_t>(t.j)];
      v[b * m + a] = s;
    }
  return v;
}

// ---------------------------------------------------------------------------------------------
// Blends and surfaces as curves.

namespace {

/// Coefficients of the product of two univariate Bernstein polynomials of degree p (degree 2p).
std::vector<Rational> bernstein_product(const std::vector<Rational>& a, const std::vector<Rational>& b) {
  const int p = static_cast<int>(a.size()) - 1;
  const int q = static_cast<int>(b.size()) - 1;
  std::vector<Rational> c(static_cast<std::size_t>(p + q + 1), Rational(0));
  for (int i = 0; i <= p; ++i)
    for (int j = 0; j <= q; ++j)
      c[static_cast<std::size_t>(i + j)] += binomial(p, i) * binomial(q, j) * a[static_cast<std::size_t>(i)] *
                                            b[static_cast<std::size_t>(j)];
  for (int k = 0; k <= p + q; ++k) c[static_cast<std::size_t>(k)] /= binomial(p + q, k);
  return c;
}

bool same_weights(const NurbsCurve& a, const NurbsCurve& b) {
  return a.degree() == b.degree() && a.knots() == b.knots() && a.weights() == b.weights();
}

bool equal_curves(const NurbsCurve& a, const NurbsCurve& b) {
  return same_weights(a, b) && a.points() == b.points() && a.closed() == b.closed();
}

/// (1 - t) C0 + t C1 for compatible curves with different weights: X = (1-t) X0 W1 + t X1 W0,
/// Y likewise, W = W0 W1 on every Bezier piece (degree 2p), joined with full-multiplicity knots.
NurbsCurve product_blend(const NurbsCurve& c0, const NurbsCurve& c1, const Rational& t) {
  const auto a = c0.bezier_pieces();
  const auto b = c1.bezier_pieces();
  if (a.size() != b.size() || a.empty()) throw DomainError("robot_curve_at: blend curves are not compatible");
  const int q = 2 * c0.degree();
  std::vector<Rational> knots;
  std::vector<RPoint> points;
  std::vector<Rational> weights;
  const Rational s = Rational(1) - t;
  for (std::size_t k = 0; k < a.size(); ++k) {
    if (a[k].u0 != b[k].u0 || a[k].u1 != b[k].u1)
      throw DomainError("robot_curve_at: blend curves have different knot spans");
    std::array<std::vector<Rational>, 3> ca, cb;
    for (const auto& h : a[k].hpoints)
      for (int r = 0; r < 3; ++r) ca[static_cast<std::size_t>(r)].push_back(h[static_cast<std::size_t>(r)]);
    for (const auto& h : b[k].hpoints)
      for (int r = 0; r < 3; ++r) cb[static_cast<std::size_t>(r)].push_back(h[static_cast<std::size_t>(r)]);
    const auto x0w1 = bernstein_product(ca[0], cb[2]), x1w0 = bernstein_product(cb[0], ca[2]);
    const auto y0w1 = bernstein_product(ca[1], cb[2]), y1w0 = bernstein_product(cb[1], ca[2]);
    const auto w = bernstein_product(ca[2], cb[2]);
    const int reps = k == 0 ? q + 1 : q;
    for (int r = 0; r < reps; ++r) knots.push_back(a[k].u0);
    for (int i = k == 0 ? 0 : 1; i <= q; ++i) {
      const auto ii = static_cast<std::size_t>(i);
      const Rational X = s * x0w1[ii] + t * x1w0[ii];
      const Rational Y = s * y0w1[ii] + t * y1w0[ii];
      points.push_back({X / w[ii], Y / w[ii]});
      weights.push_back(w[ii]);
    }
  }
  for (int r = 0; r <= q; ++r) knots.push_back(a.back().u1);
  return NurbsCurve(q, std::move(knots), std::move(points), std::move(weights), c0.closed());
}

}  // namespace

NurbsCurve robot_curve_at(const Robot& robot, const Rational& t) {
  switch (robot.kind) {
    case RobotKind::ParametricBlend: {
      if (robot.curves.size() != 2) throw DomainError("robot_curve_at: a parametric blend needs two curves");
      const NurbsCurve& c0 = robot.curves[0];
      const NurbsCurve& c1 = robot.curves[1];
      if (t.is_zero() || equal_curves(c0, c1)) return c0;
      if (t == Rational(1)) return c1;
      if (c0.points().size() != c1.points().size() || c0.degree() != c1.degree() || c0.knots() != c1.knots())
        throw DomainError("robot_curve_at: blend curves are not compatible");
      if (!same_weights(c0, c1)) return product_blend(c0, c1, t);
      std::vector<RPoint> pts;
      const Rational s = Rational(1) - t;
      for (std::size_t i = 0; i < c0.points().size(); ++i)
        pts.push_back({s * c0.points()[i][0] + t * c1.points()[i][0], s * c0.points()[i][1] + t * c1.points()[i][1]});
      return NurbsCurve(c0.degree(), c0.knots(), std::move(pts), c0.weights(), c0.closed());
    }
    case RobotKind::ParametricSurface: {
      NurbsCurve c = robot.surface.curve_at(t);
      return NurbsCurve(c.degree(), c.knots(), c.points(), c.weights(), true);
    }
    default: throw DomainError(std::string("robot_curve_at: the robot kind ") + to_string(robot.kind) + " is implicit");
  }
}

NurbsCurve robot_curve_at(const Robot& robot, double t) { return robot_curve_at(robot, Rational(t)); }

std::vector<RobotPatch> robot_patches(const Robot& robot) {
  switch (robot.kind) {
    case RobotKind::ParametricBlend:
      if (robot.curves.size() != 2) throw DomainError("robot_patches: a parametric blend needs two curves");
      return blend_patches(robot.curves[0], robot.curves[1]);
    case RobotKind::ParametricSurface: return surface_patches(robot.surface);
    default: throw DomainError(std::string("robot_patches: the robot kind ") + to_string(robot.kind) + " is implicit");
  }
}

ImplicitRobotFamily implicit_family_exact(const Robot& robot) {
  std::map<std::array<int, 3>, Rational> c;
  if (robot.kind == RobotKind::ImplicitBlend) {
    if (robot.polys.size() != 2) throw DomainError("implicit_family_exact: an implicit blend needs two polynomials");
    for (const auto& m : robot.polys[0].terms) {  // (1 - t) P1
      c[{m.i, m.j, 0}] += m.c;
      c[{m.i, m.j, 1}] -= m.c;
    }
    for (const auto& m : robot.polys[1].terms) c[{m.i, m.j, 1}] += m.c;  // t P2
  } else if (robot.kind == RobotKind::ImplicitVolume) {
    for (const auto& m : robot.poly.terms) c[{m.i, m.j, m.k}] += m.c;
  } else {
    throw DomainError("implicit_family_exact: not an implicit robot");
  }
  ImplicitRobotFamily out;
  for (const auto& [e, v] : c)
    if (!v.is_zero()) out.terms.push_back({e[0], e[1], e[2], v});
  out.box = robot.box;
  return out;
}

NurbsSurface reversed_in_u(const NurbsSurface& s) {
  const auto deg = s.degree();
  auto knots = s.knots();
  const auto& ku = s.knots()[0];
  const std::size_t nu = s.points().size();
  // Mirror about the middle of the domain so that the domain is unchanged.
  const Rational c = ku[static_cast<std::size_t>(deg[0])] + ku[nu];
  std::vector<Rational> mirrored;
  for (std::size_t i = ku.size(); i-- > 0;) mirrored.push_back(c - ku[i]);
  knots[0] = std::move(mirrored);
  auto points = s.points();
  std::reverse(points.begin(), points.end());
  auto weights = s.weights();
  std::reverse(weights.begin(), weights.end());
  return NurbsSurface(deg, std::move(knots), std::move(points), std::move(weights));
}

// ---------------------------------------------------------------------------------------------
// Reading.

namespace {

using json = nlohmann::json;

std::string join_path(const std::string& base, const std::string& key) {
  if (base.empty()) return key;
  if (key.empty()) return base;
  if (key[0] == '[') return base + key;
  return base + "." + key;
}
std::string index_path(const std::string& base, std::size_t i) { return base + "[" + std::to_string(i) + "]"; }

/// A string made safe for a one-line message: control characters escaped, long text cut.
std::string printable(std::string_view s, std::size_t max_len = 48) {
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (out.size() >= max_len) {
      out += "...";
      break;
    }
    const auto c = static_cast<unsigned char>(s[i]);
    if (c < 0x20 || c == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string fmt_double(double d) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.10g", d);
  return buf;
}

std::string fmt_rational(const Rational& q) { return format_rational(q); }

std::string type_of(const json& j) {
  switch (j.type()) {
    case json::value_t::null: return "null";
    case json::value_t::object: return "an object";
    case json::value_t::array: return "an array";
    case json::value_t::string: return "a string";
    case json::value_t::boolean: return "a boolean";
    case json::value_t::number_integer:
    case json::value_t::number_unsigned:
    case json::value_t::number_float: return "a number";
    default: return "an unsupported value";
  }
}

/// Exact value of a number string: "p/q" (integers, q != 0) or a decimal "[-+]d[.d][e[-+]d]"
/// ("0.1" is 1/10). nullopt for anything else. (Digits are always read in base 10: leading
/// zeros are not an octal prefix.) The exponent must already be known to be small.
std::optional<Rational> parse_exact_number(std::string_view s) {
  try {
    return Rational::parse(s);
  } catch (const DomainError&) {
    return std::nullopt;
  }
}

const Rational& huge_bound() {
  static const Rational r = *parse_exact_number("1e150");
  return r;
}
const Rational& tiny_bound() {
  static const Rational r = *parse_exact_number("1e-150");
  return r;
}

/// Lower-case copy without a leading sign (for spotting "NaN", "-inf", "Infinity").
std::string bare_lower(std::string_view s) {
  if (!s.empty() && (s[0] == '+' || s[0] == '-')) s.remove_prefix(1);
  std::string r;
  for (char c : s) r += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

/// The decimal exponent written in a number string ("1e-400" -> -400), 0 if none; nullopt when
/// it is too long to be meaningful.
std::optional<long> written_exponent(std::string_view s) {
  if (s.find('/') != std::string_view::npos) return 0;
  const auto e = s.find_first_of("eE");
  if (e == std::string_view::npos) return 0;
  std::string_view es = s.substr(e + 1);
  bool neg = false;
  if (!es.empty() && (es[0] == '+' || es[0] == '-')) {
    neg = es[0] == '-';
    es.remove_prefix(1);
  }
  if (es.empty() || es.size() > 6) return std::nullopt;
  long v = 0;
  for (char c : es) {
    if (c < '0' || c > '9') return 0;  // parse_exact_number will reject the text
    v = v * 10 + (c - '0');
  }
  return neg ? -v : v;
}

class SceneReader {
 public:
  SceneReader(std::string file, const SceneReadOptions& options) : file_(std::move(file)), options_(options) {}

  Scene read(const std::string& text) {
    json doc;
    try {
      doc = json::parse(text);
    } catch (const json::parse_error& e) {
      fail("$", "malformed JSON: " + strip_json_prefix(e.what()) + " (byte " + std::to_string(e.byte) + ")");
    } catch (const json::exception& e) {
      // A number literal beyond the double range ("1e400") is out_of_range.406, which carries no
      // position: find the literal it quotes to say where it is.
      std::string msg = strip_json_prefix(e.what());
      const auto q0 = msg.find('\''), q1 = msg.rfind('\'');
      if (q0 != std::string::npos && q1 > q0 + 1) {
        const std::string literal = msg.substr(q0 + 1, q1 - q0 - 1);
        const auto at = text.find(literal);
        if (at != std::string::npos) {
          const std::size_t line = 1 + static_cast<std::size_t>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(at), '\n'));
          const auto nl = text.rfind('\n', at);
          const std::size_t column = at - (nl == std::string::npos ? 0 : nl + 1) + 1;
          msg += " at line " + std::to_string(line) + ", column " + std::to_string(column);
        }
      }
      fail("$", "malformed JSON: " + msg + " (numbers must be finite doubles; |x| <= 1e150)");
    }
    scene_.source = file_;
    read_document(doc);
    return std::move(scene_);
  }

 private:
  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw SceneError(file_, path, message);
  }

  static std::string strip_json_prefix(std::string what) {
    // "[json.exception.parse_error.101] parse error at line 1, column 2: ..." -> "parse error at ..."
    if (!what.empty() && what[0] == '[') {
      const auto close = what.find("] ");
      if (close != std::string::npos) what = what.substr(close + 2);
    }
    return printable(what, 200);
  }

  /// Accounts for the cost of validating one curve or surface (see kMaxCurveWork).
  void charge_work(long long work, const std::string& path, const std::string& what) {
    if (work > kMaxCurveWork)
      fail(path, "too large: " + what + " exceed the size limit (points x (degree + 1)^2 <= " +
                     std::to_string(kMaxCurveWork) + ")");
    work_ += work;
    if (work_ > kMaxSceneWork)
      fail(path, "too large: the curves of this scene exceed the total size limit (sum of points x (degree + 1)^2 <= " +
                     std::to_string(kMaxSceneWork) + ")");
  }

  void note(std::string text) {
    if (scene_.notes.size() < 64) scene_.notes.push_back(std::move(text));
  }

  // ---- generic JSON access ---------------------------------------------------------------

  const json& object(const json& j, const std::string& path, const char* what) const {
    if (!j.is_object()) fail(path, std::string("expected ") + what + " (a JSON object), got " + type_of(j));
    return j;
  }

  /// Records unknown keys of an object (ignored, listed in the notes).
  void unknown_fields(const json& obj, const std::string& path, std::initializer_list<const char*> known) {
    std::size_t unknown = 0;
    for (auto it = obj.begin(); it != obj.end(); ++it) {
      bool ok = false;
      for (const char* k : known) ok = ok || it.key() == k;
      if (ok) continue;
      if (++unknown <= 8) note("ignored unknown field " + join_path(path, "\"" + printable(it.key()) + "\""));
    }
    if (unknown > 8) note("ignored " + std::to_string(unknown - 8) + " more unknown fields in " + (path.empty() ? "$" : path));
  }

  const json& required(const json& obj, const std::string& path, const char* key) const {
    auto it = obj.find(key);
    if (it == obj.end()) fail(join_path(path, key), std::string("missing field \"") + key + "\"");
    return *it;
  }
  const json* optional(const json& obj, const char* key) const {
    auto it = obj.find(key);
    return it == obj.end() ? nullptr : &*it;
  }

  const json& array(const json& j, const std::string& path, std::size_t min_size, std::size_t max_size,
                    const std::string& what) const {
    if (!j.is_array()) fail(path, "expected " + what + ", got " + type_of(j));
    if (j.size() < min_size || j.size() > max_size) {
      std::string want = min_size == max_size ? std::to_string(min_size)
                         : max_size == std::numeric_limits<std::size_t>::max()
                             ? "at least " + std::to_string(min_size)
                             : std::to_string(min_size) + " to " + std::to_string(max_size);
      fail(path, "expected " + what + " with " + want + " entries, got " + std::to_string(j.size()));
    }
    return j;
  }

  bool boolean(const json& j, const std::string& path) const {
    if (!j.is_boolean()) fail(path, "expected true or false, got " + type_of(j));
    return j.get<bool>();
  }

  std::string string(const json& j, const std::string& path) const {
    if (!j.is_string()) fail(path, "expected a string, got " + type_of(j));
    return j.get<std::string>();
  }

  long long integer(const json& j, const std::string& path, long long lo, long long hi, const std::string& what) const {
    long long v = 0;
    if (j.is_number_unsigned()) {
      const auto u = j.get<std::uint64_t>();
      if (u > static_cast<std::uint64_t>(hi)) fail(path, what + " must be at most " + std::to_string(hi) + ", got " + std::to_string(u));
      v = static_cast<long long>(u);
    } else if (j.is_number_integer()) {
      v = j.get<std::int64_t>();
    } else {
      std::string got = type_of(j);
      if (j.is_number_float()) got = "the non-integer number " + fmt_double(j.get<double>());
      fail(path, what + " must be an integer, got " + got);
    }
    if (v < lo) fail(path, what + " must be at least " + std::to_string(lo) + ", got " + std::to_string(v));
    if (v > hi) fail(path, what + " must be at most " + std::to_string(hi) + ", got " + std::to_string(v));
    return v;
  }

  /// A number: JSON number (exact binary value) or exact string; finite, 1e-150 <= |x| <= 1e150 or 0.
  Rational number(const json& j, const std::string& path) const {
    Rational q;
    if (j.is_number_unsigned()) {
      q = *parse_exact_number(std::to_string(j.get<std::uint64_t>()));
    } else if (j.is_number_integer()) {
      q = Rational(static_cast<long long>(j.get<std::int64_t>()));
    } else if (j.is_number_float()) {
      const double d = j.get<double>();
      if (std::isnan(d)) fail(path, "NaN is not a number");
      if (!std::isfinite(d)) fail(path, "number out of the range of doubles (infinite)");
      q = Rational(d);
    } else if (j.is_string()) {
      const auto& s = j.get_ref<const std::string&>();
      const std::string low = bare_lower(s);
      if (low == "nan") fail(path, "NaN is not a number");
      if (low == "inf" || low == "infinity") fail(path, "infinite values are not allowed");
      if (s.size() > kMaxNumberText)
        fail(path, "number text longer than " + std::to_string(kMaxNumberText) + " characters");
      const auto e = written_exponent(s);
      if (!e || *e > 400 || *e < -400) fail(path, "number \"" + printable(s) + "\" has an out-of-range exponent");
      const auto parsed = parse_exact_number(s);
      if (!parsed)
        fail(path, "expected a number, got the string \"" + printable(s) +
                       "\" (strings must be exact numbers like \"1/3\" or \"0.1\")");
      q = *parsed;
    } else {
      fail(path, "expected a number, got " + type_of(j));
    }
    if (abs(q) > huge_bound())
      fail(path, "|value| = " + fmt_double(q.to_double()) +
                     " exceeds 1e150 (the constraint arithmetic would overflow)");
    if (!q.is_zero() && abs(q) < tiny_bound())
      fail(path, "|value| = " + fmt_double(q.to_double()) + " is below 1e-150 (use 0 or a larger value)");
    return q;
  }

  // ---- document ---------------------------------------------------------------------------

  void read_document(const json& doc) {
    object(doc, "$", "a scene");
    const json& fmt = required(doc, "", "format");
    if (!fmt.is_string()) fail("format", "expected the string \"kcontact-scene/1\", got " + type_of(fmt));
    if (fmt.get_ref<const std::string&>() != "kcontact-scene/1")
      fail("format", "unknown format \"" + printable(fmt.get_ref<const std::string&>()) +
                         "\" (this reader knows only \"kcontact-scene/1\")");
    unknown_fields(doc, "", {"format", "description", "robot", "obstacles", "start", "goal"});
    if (const json* d = optional(doc, "description")) {
      if (d->is_string()) {
        scene_.description.push_back(d->get<std::string>());
      } else {
        array(*d, "description", 0, 4096, "a string or a list of strings");
        for (std::size_t i = 0; i < d->size(); ++i) scene_.description.push_back(string((*d)[i], index_path("description", i)));
      }
    }
    read_robot(required(doc, "", "robot"), "robot");
    const json& obs = array(required(doc, "", "obstacles"), "obstacles", 0, kMaxObstacles, "a list of curves");
    for (std::size_t i = 0; i < obs.size(); ++i) {
      const std::string path = index_path("obstacles", i);
      scene_.obstacles.push_back(read_curve(obs[i], path));
    }
    if (const json* s = optional(doc, "start")) scene_.start = read_configuration(*s, "start");
    if (const json* g = optional(doc, "goal")) scene_.goal = read_configuration(*g, "goal");
  }

  Configuration read_configuration(const json& j, const std::string& path) {
    object(j, path, "a configuration {x, y, theta, t}");
    unknown_fields(j, path, {"x", "y", "theta", "t"});
    Configuration c;
    c.x = number(required(j, path, "x"), join_path(path, "x")).to_double();
    c.y = number(required(j, path, "y"), join_path(path, "y")).to_double();
    c.theta = number(required(j, path, "theta"), join_path(path, "theta")).to_double();
    const Rational t = number(required(j, path, "t"), join_path(path, "t"));
    if (t < Rational(0) || t > Rational(1)) fail(join_path(path, "t"), "t must be in [0, 1], got " + fmt_rational(t));
    c.t = t.to_double();
    return c;
  }

  // ---- curves -----------------------------------------------------------------------------

  std::vector<Rational> knot_vector(const json& j, const std::string& path, std::size_t count, int degree,
                                    std::size_t npoints, const char* what) const {
    if (!j.is_array()) fail(path, std::string("expected ") + what + " (a list of numbers), got " + type_of(j));
    if (j.size() != count)
      fail(path, "has " + std::to_string(j.size()) + " knots; a degree-" + std::to_string(degree) + " " + what + " with " +
                     std::to_string(npoints) + " control points needs " + std::to_string(count) +
                     " (points + degree + 1)");
    std::vector<Rational> knots;
    for (std::size_t i = 0; i < j.size(); ++i) {
      knots.push_back(number(j[i], index_path(path, i)));
      if (i > 0 && knots[i] < knots[i - 1])
        fail(index_path(path, i), "knots must be non-decreasing: knots[" + std::to_string(i) + "] = " +
                                      fmt_rational(knots[i]) + " < knots[" + std::to_string(i - 1) + "] = " +
                                      fmt_rational(knots[i - 1]));
    }
    return knots;
  }

  RPoint point(const json& j, const std::string& path) const {
    if (!j.is_array() || j.size() != 2)
      fail(path, "expected a point [x, y], got " + (j.is_array() ? "an array of " + std::to_string(j.size()) + " entries" : type_of(j)));
    return {number(j[0], index_path(path, 0)), number(j[1], index_path(path, 1))};
  }

  Rational weight(const json& j, const std::string& path) const {
    Rational w = number(j, path);
    if (w.sign() <= 0) fail(path, "weights must be > 0, got " + fmt_rational(w));
    return w;
  }

  void report_issues(const std::vector<CurveIssue>& issues, const std::string& path) const {
    if (issues.empty()) return;
    std::string msg = issues.front().message;
    if (issues.size() > 1) msg += " (and " + std::to_string(issues.size() - 1) + " more problems)";
    fail(join_path(path, issues.front().path), msg);
  }

  NurbsCurve read_curve(const json& j, const std::string& path) {
    object(j, path, "a curve {degree, knots, points, weights, closed}");
    unknown_fields(j, path, {"degree", "knots", "points", "weights", "closed"});
    const std::string dpath = join_path(path, "degree");
    const json& dj = required(j, path, "degree");
    const long long dv = integer(dj, dpath, std::numeric_limits<long long>::min(), kMaxDegree, "the degree");
    if (dv < 2)
      fail(dpath, "degree " + std::to_string(dv) +
                      " is below 2: curves must be C^1 and curved (a degree-1 curve has a kink at every interior knot)");
    const int degree = static_cast<int>(dv);
    const std::string ppath = join_path(path, "points");
    const json& pj = array(required(j, path, "points"), ppath, static_cast<std::size_t>(degree) + 1,
                           static_cast<std::size_t>(kMaxControlPoints),
                           "a list of control points (a degree-" + std::to_string(degree) + " curve has at least " +
                               std::to_string(degree + 1) + ")");
    charge_work(static_cast<long long>(pj.size()) * (degree + 1) * (degree + 1), ppath,
                std::to_string(pj.size()) + " control points of degree " + std::to_string(degree));
    std::vector<RPoint> points;
    for (std::size_t i = 0; i < pj.size(); ++i) points.push_back(point(pj[i], index_path(ppath, i)));
    const std::size_t n = points.size();
    std::vector<Rational> knots = knot_vector(required(j, path, "knots"), join_path(path, "knots"),
                                              n + static_cast<std::size_t>(degree) + 1, degree, n, "curve");
    std::vector<Rational> weights;
    if (const json* wj = optional(j, "weights")) {
      const std::string wpath = join_path(path, "weights");
      if (!wj->is_array()) fail(wpath, "expected a list of weights, got " + type_of(*wj));
      if (wj->size() != n)
        fail(wpath, "has " + std::to_string(wj->size()) + " weights for " + std::to_string(n) + " control points (one each)");
      for (std::size_t i = 0; i < n; ++i) weights.push_back(weight((*wj)[i], index_path(wpath, i)));
    }
    bool closed = false;
    if (const json* cj = optional(j, "closed")) closed = boolean(*cj, join_path(path, "closed"));
    NurbsCurve c(degree, std::move(knots), std::move(points), std::move(weights), closed);
    report_issues(c.validate(2), path);
    return c;
  }

  // ---- robot ------------------------------------------------------------------------------

  void read_t_star(const json& robot, const std::string& path) {
    const std::string tpath = join_path(path, "t_star");
    const json& tj = required(robot, path, "t_star");
    std::vector<std::pair<Rational, std::string>> values;
    if (tj.is_array()) {
      if (tj.empty()) fail(tpath, "t_star must be a number or a non-empty list of numbers, got an empty list");
      if (tj.size() > static_cast<std::size_t>(kMaxTStar))
        fail(tpath, "at most " + std::to_string(kMaxTStar) + " t_star values, got " + std::to_string(tj.size()));
      for (std::size_t i = 0; i < tj.size(); ++i) values.emplace_back(number(tj[i], index_path(tpath, i)), index_path(tpath, i));
    } else if (tj.is_number() || tj.is_string()) {
      values.emplace_back(number(tj, tpath), tpath);
    } else {
      fail(tpath, "t_star must be a number or a non-empty list of numbers, got " + type_of(tj));
    }
    Robot& r = scene_.robot;
    r.t_star.clear();
    r.t_star_exact.clear();
    for (std::size_t i = 0; i < values.size(); ++i) {
      const auto& [t, p] = values[i];
      if (t < Rational(0) || t > Rational(1)) fail(p, "t_star must be in [0, 1], got " + fmt_rational(t));
      for (std::size_t k = 0; k < i; ++k)
        if (values[k].first == t) fail(p, "t_star values must be distinct (" + fmt_rational(t) + " appears twice)");
      r.t_star_exact.push_back(t);
      r.t_star.push_back(t.to_double());
    }
  }

  void read_robot(const json& j, const std::string& path) {
    object(j, path, "a robot {kind, ...}");
    const json& kj = required(j, path, "kind");
    const std::string kpath = join_path(path, "kind");
    const std::string valid = "parametric-blend, parametric-surface, implicit-blend, implicit-volume";
    if (!kj.is_string()) fail(kpath, "expected the robot kind (one of " + valid + "), got " + type_of(kj));
    const std::string& kind = kj.get_ref<const std::string&>();
    Robot& r = scene_.robot;
    if (kind == "parametric-blend") {
      r.kind = RobotKind::ParametricBlend;
      unknown_fields(j, path, {"kind", "t_star", "curves"});
    } else if (kind == "parametric-surface") {
      r.kind = RobotKind::ParametricSurface;
      unknown_fields(j, path, {"kind", "t_star", "surface"});
    } else if (kind == "implicit-blend") {
      r.kind = RobotKind::ImplicitBlend;
      unknown_fields(j, path, {"kind", "t_star", "polys", "box"});
    } else if (kind == "implicit-volume") {
      r.kind = RobotKind::ImplicitVolume;
      unknown_fields(j, path, {"kind", "t_star", "poly", "box"});
    } else {
      fail(kpath, "unknown robot kind \"" + printable(kind) + "\" (valid kinds: " + valid + ")");
    }
    read_t_star(j, path);
    switch (r.kind) {
      case RobotKind::ParametricBlend: read_blend(j, path); break;
      case RobotKind::ParametricSurface: read_surface(j, path); break;
      case RobotKind::ImplicitBlend:
      case RobotKind::ImplicitVolume: read_implicit(j, path); break;
    }
  }

  std::string orientation_fix_hint() const {
    return "; the robot must be closed and counter-clockwise (solid on the left). Fix: kcontact validate " + file_ +
           " --fix-orientation -o FIXED.json writes the scene with the curve reversed";
  }

  /// Signed area of a closed robot boundary, rejecting degenerate ones. Returns the area.
  double robot_area(const NurbsCurve& c, const std::string& path, const std::string& what) const {
    const double area = c.signed_area();
    const auto bb = c.bounding_box();
    const double diag2 = (bb[2] - bb[0]) * (bb[2] - bb[0]) + (bb[3] - bb[1]) * (bb[3] - bb[1]);
    if (!std::isfinite(area)) fail(path, what + " has no finite signed area");
    if (std::abs(area) <= 1e-12 * diag2)
      fail(path, what + " encloses no area (signed area " + fmt_double(area) + "): a degenerate robot");
    return area;
  }

  void read_blend(const json& j, const std::string& path) {
    const std::string cpath = join_path(path, "curves");
    const json& cj = required(j, path, "curves");
    if (!cj.is_array()) fail(cpath, "expected a list of two curves, got " + type_of(cj));
    if (cj.size() != 2)
      fail(cpath, "a parametric-blend robot has exactly two curves (C1 at t = 0, C2 at t = 1), got " + std::to_string(cj.size()));
    Robot& r = scene_.robot;
    r.curves.clear();
    for (std::size_t i = 0; i < 2; ++i) {
      const std::string path_i = index_path(cpath, i);
      NurbsCurve c = read_curve(cj[i], path_i);
      if (!c.closed())
        fail(join_path(path_i, "closed"),
             "robot curves must be closed (\"closed\": true): the robot is the region on the left of a closed "
             "counter-clockwise curve");
      const double area = robot_area(c, path_i, "the robot curve");
      if (area < 0) {
        if (!options_.fix_orientation)
          fail(path_i, "the robot curve runs clockwise (signed area " + fmt_double(area) + ")" + orientation_fix_hint());
        c = c.reversed();
        note(path_i + ": reversed (it ran clockwise, signed area " + fmt_double(area) + ")");
      }
      r.curves.push_back(std::move(c));
    }
    {
      // What make_compatible will build: with a degree change every piece of either curve becomes
      // a Bezier piece of the higher degree; otherwise the knot vectors are merged.
      const auto& a = r.curves[0];
      const auto& b = r.curves[1];
      const long long P = std::max(a.degree(), b.degree());
      const long long pieces = static_cast<long long>(a.breakpoints().size() + b.breakpoints().size()) + 2;
      const long long points = a.degree() != b.degree() ? pieces * P + 1
                                                        : static_cast<long long>(a.points().size() + b.points().size());
      charge_work(2 * points * (P + 1) * (P + 1), cpath, "the two blend curves made compatible (about " +
                                                             std::to_string(points) + " control points of degree " +
                                                             std::to_string(P) + " each)");
    }
    std::vector<std::string> notes;
    try {
      notes = make_compatible(r.curves[0], r.curves[1]);
    } catch (const DomainError& e) {
      fail(cpath, std::string("the two blend curves cannot be made compatible: ") + printable(e.what(), 200));
    }
    for (auto& n : notes) note(cpath + ": made compatible: " + n);
    for (std::size_t i = 0; i < r.t_star.size(); ++i) {
      const Rational t = r.t_star_exact[i];
      if (t.is_zero() || t == Rational(1)) continue;
      const std::string tp = r.t_star.size() == 1 ? join_path(path, "t_star") : index_path(join_path(path, "t_star"), i);
      const double area = robot_area(robot_curve_at(r, t), tp, "the blended robot at t = " + fmt_rational(t));
      if (area < 0)
        fail(tp, "the blended robot at t = " + fmt_rational(t) + " runs clockwise (signed area " + fmt_double(area) +
                     ") although both curves run counter-clockwise: the blend turns inside out");
    }
  }

  std::vector<std::vector<Rational>> weight_grid(const json& j, const std::string& path, std::size_t nu, std::size_t nt) const {
    if (!j.is_array() || j.size() != nu)
      fail(path, "expected " + std::to_string(nu) + " rows of weights (one per u control point), got " +
                     (j.is_array() ? std::to_string(j.size()) : type_of(j)));
    std::vector<std::vector<Rational>> w(nu);
    for (std::size_t i = 0; i < nu; ++i) {
      const std::string ri = index_path(path, i);
      if (!j[i].is_array() || j[i].size() != nt)
        fail(ri, "expected " + std::to_string(nt) + " weights (one per t control point), got " +
                     (j[i].is_array() ? std::to_string(j[i].size()) : type_of(j[i])));
      for (std::size_t k = 0; k < nt; ++k) w[i].push_back(weight(j[i][k], index_path(ri, k)));
    }
    return w;
  }

  void read_surface(const json& j, const std::string& path) {
    const std::string spath = join_path(path, "surface");
    const json& sj = object(required(j, path, "surface"), spath, "a surface {degree, knots, points, weights}");
    unknown_fields(sj, spath, {"degree", "knots", "points", "weights"});
    const std::string dpath = join_path(spath, "degree");
    const json& dj = array(required(sj, spath, "degree"), dpath, 2, 2, "[degree in u, degree in t]");
    const long long dul = integer(dj[0], index_path(dpath, 0), std::numeric_limits<long long>::min(), kMaxDegree, "the degree in u");
    const long long dtl = integer(dj[1], index_path(dpath, 1), std::numeric_limits<long long>::min(), kMaxDegree, "the degree in t");
    if (dul < 2)
      fail(index_path(dpath, 0), "degree " + std::to_string(dul) + " in u is below 2: the robot boundary must be C^1 and curved");
    if (dtl < 1) fail(index_path(dpath, 1), "degree " + std::to_string(dtl) + " in t is below 1: the robot would not deform");
    const int du = static_cast<int>(dul), dt = static_cast<int>(dtl);
    const std::string ppath = join_path(spath, "points");
    const json& pj = array(required(sj, spath, "points"), ppath, static_cast<std::size_t>(du) + 1,
                           static_cast<std::size_t>(kMaxControlPoints),
                           "rows of control points (one row per u index, at least degree + 1)");
    std::size_t nt = 0;
    std::vector<std::vector<RPoint>> points(pj.size());
    for (std::size_t i = 0; i < pj.size(); ++i) {
      const std::string ri = index_path(ppath, i);
      const json& row = pj[i];
      if (!row.is_array()) fail(ri, "expected a row of control points (one per t index), got " + type_of(row));
      if (i == 0) {
        nt = row.size();
        if (nt < static_cast<std::size_t>(dt) + 1)
          fail(ri, "a degree-" + std::to_string(dt) + " direction needs at least " + std::to_string(dt + 1) +
                       " control points, got " + std::to_string(nt));
        if (nt * pj.size() > static_cast<std::size_t>(kMaxControlPoints))
          fail(ppath, "more than " + std::to_string(kMaxControlPoints) + " control points");
        charge_work(static_cast<long long>(nt * pj.size()) * (du + 1) * (du + 1) * (dt + 1), ppath,
                    std::to_string(pj.size()) + " x " + std::to_string(nt) + " control points of degree [" +
                        std::to_string(du) + ", " + std::to_string(dt) + "]");
      } else if (row.size() != nt) {
        fail(ri, "rows must have equal length: this row has " + std::to_string(row.size()) + " points, row 0 has " +
                     std::to_string(nt));
      }
      for (std::size_t k = 0; k < row.size(); ++k) points[i].push_back(point(row[k], index_path(ri, k)));
    }
    const std::size_t nu = points.size();
    const std::string kpath = join_path(spath, "knots");
    const json& kj = array(required(sj, spath, "knots"), kpath, 2, 2, "[knots in u, knots in t]");
    std::array<std::vector<Rational>, 2> knots{
        knot_vector(kj[0], index_path(kpath, 0), nu + static_cast<std::size_t>(du) + 1, du, nu, "u direction"),
        knot_vector(kj[1], index_path(kpath, 1), nt + static_cast<std::size_t>(dt) + 1, dt, nt, "t direction")};
    std::vector<std::vector<Rational>> weights;
    if (const json* wj = optional(sj, "weights")) weights = weight_grid(*wj, join_path(spath, "weights"), nu, nt);
    const Rational t_lo = knots[1][static_cast<std::size_t>(dt)], t_hi = knots[1][nt];
    NurbsSurface s(std::array<int, 2>{du, dt}, std::move(knots), std::move(points), std::move(weights));
    report_issues(s.validate(2), spath);
    if (t_lo != Rational(0) || t_hi != Rational(1))
      fail(index_path(kpath, 1), "the deformation parameter t must run over [0, 1]; this knot vector's domain is [" +
                                     fmt_rational(t_lo) + ", " + fmt_rational(t_hi) + "]");
    Robot& r = scene_.robot;
    r.surface = std::move(s);
    // The boundary must be a closed CCW curve at every t; checked at the ends, the t breakpoints
    // and every t_star (the rigid slices the planner uses).
    std::vector<Rational> ts{Rational(0)};
    const auto& kt = r.surface.knots()[1];
    for (std::size_t i = static_cast<std::size_t>(dt) + 1; i < nt; ++i)
      if (kt[i] != ts.back() && kt[i] < Rational(1)) ts.push_back(kt[i]);
    for (const Rational& t : r.t_star_exact) ts.push_back(t);
    ts.push_back(Rational(1));
    std::sort(ts.begin(), ts.end());
    ts.erase(std::unique(ts.begin(), ts.end()), ts.end());
    int negative = 0;
    std::string first_neg, first_pos;
    if (const auto closure = r.surface.closure_issues(); !closure.empty())
      fail(spath, "the robot boundary must be a closed C^1 curve at every t: " + closure.front().message);
    for (const Rational& t : ts) {
      const NurbsCurve c = r.surface.curve_at(t);
      const NurbsCurve closed(c.degree(), c.knots(), c.points(), c.weights(), true);
      const auto issues = closed.validate(2);
      if (!issues.empty())
        fail(spath, "the robot boundary at t = " + fmt_rational(t) + " is not a closed C^1 curve: " + issues.front().message);
      const double area = robot_area(closed, spath, "the robot boundary at t = " + fmt_rational(t));
      if (area < 0) {
        ++negative;
        if (first_neg.empty()) first_neg = fmt_rational(t) + " (signed area " + fmt_double(area) + ")";
      } else if (first_pos.empty()) {
        first_pos = fmt_rational(t);
      }
    }
    if (negative > 0 && negative < static_cast<int>(ts.size()))
      fail(spath, "the robot boundary changes orientation: counter-clockwise at t = " + first_pos + ", clockwise at t = " +
                      first_neg);
    if (negative > 0) {
      if (!options_.fix_orientation)
        fail(spath, "the robot boundary runs clockwise in u (at t = " + first_neg + ")" + orientation_fix_hint());
      r.surface = reversed_in_u(r.surface);
      note(spath + ": reversed in u (it ran clockwise)");
    }
  }

  // ---- implicit robots --------------------------------------------------------------------

  template <class Term, int N>
  std::vector<Term> monomials(const json& j, const std::string& path, const char* vars) {
    const std::string mpath = join_path(path, "monomials");
    object(j, path, N == 3 ? "a polynomial {monomials: [[i, j, c], ...]}" : "a polynomial {monomials: [[i, j, k, c], ...]}");
    unknown_fields(j, path, {"monomials"});
    const json& mj = array(required(j, path, "monomials"), mpath, 0, static_cast<std::size_t>(kMaxMonomials), "a list of monomials");
    std::map<std::array<int, N - 1>, Rational> sum;
    for (std::size_t m = 0; m < mj.size(); ++m) {
      const std::string tp = index_path(mpath, m);
      const json& t = mj[m];
      if (!t.is_array() || t.size() != static_cast<std::size_t>(N))
        fail(tp, std::string("a monomial is [") + (N == 3 ? "i, j, c" : "i, j, k, c") + "] for c " + vars + " (" +
                     std::to_string(N) + " entries), got " +
                     (t.is_array() ? "an array of " + std::to_string(t.size()) + " entries" : type_of(t)));
      std::array<int, N - 1> e{};
      for (int v = 0; v < N - 1; ++v) {
        const std::string ep = index_path(tp, static_cast<std::size_t>(v));
        const json& ej = t[static_cast<std::size_t>(v)];
        if (!ej.is_number_integer() || (!ej.is_number_unsigned() && ej.get<std::int64_t>() < 0)) {
          std::string got = type_of(ej);
          if (ej.is_number_float()) got = fmt_double(ej.get<double>());
          else if (ej.is_number_integer()) got = std::to_string(ej.get<std::int64_t>());
          fail(ep, "an exponent must be a non-negative integer, got " + got);
        }
        e[static_cast<std::size_t>(v)] = static_cast<int>(integer(ej, ep, 0, kMaxExponent, "an exponent"));
      }
      sum[e] += number(t[static_cast<std::size_t>(N - 1)], index_path(tp, static_cast<std::size_t>(N - 1)));
    }
    std::vector<Term> terms;
    for (const auto& [e, c] : sum) {
      if (c.is_zero()) continue;
      if constexpr (N == 3) terms.push_back(Term{e[0], e[1], c});
      else terms.push_back(Term{e[0], e[1], e[2], c});
    }
    return terms;
  }

  void read_implicit(const json& j, const std::string& path) {
    Robot& r = scene_.robot;
    if (r.kind == RobotKind::ImplicitBlend) {
      const std::string ppath = join_path(path, "polys");
      const json& pj = required(j, path, "polys");
      if (!pj.is_array()) fail(ppath, "expected a list of two polynomials, got " + type_of(pj));
      if (pj.size() != 2)
        fail(ppath, "an implicit-blend robot has exactly two polynomials (P1 at t = 0, P2 at t = 1), got " +
                        std::to_string(pj.size()));
      r.polys.clear();
      for (std::size_t i = 0; i < 2; ++i)
        r.polys.push_back(ImplicitPoly2{monomials<ImplicitPoly2::Term, 3>(pj[i], index_path(ppath, i), "x^i y^j")});
    } else {
      r.poly = ImplicitPoly3{monomials<ImplicitPoly3::Term, 4>(required(j, path, "poly"), join_path(path, "poly"), "x^i y^j t^k")};
    }
    const std::string bpath = join_path(path, "box");
    const json& bj = array(required(j, path, "box"), bpath, 4, 4, "a box [xmin, ymin, xmax, ymax]");
    for (std::size_t i = 0; i < 4; ++i) r.box[i] = number(bj[i], index_path(bpath, i));
    if (!(r.box[0] < r.box[2]))
      fail(bpath, "the box needs xmin < xmax, got xmin = " + fmt_rational(r.box[0]) + ", xmax = " + fmt_rational(r.box[2]));
    if (!(r.box[1] < r.box[3]))
      fail(bpath, "the box needs ymin < ymax, got ymin = " + fmt_rational(r.box[1]) + ", ymax = " + fmt_rational(r.box[3]));
    prove_box_bounds_robot(bpath);
    const std::string what = r.kind == RobotKind::ImplicitBlend ? "polys" : "poly";
    for (std::size_t i = 0; i < r.t_star.size(); ++i) check_nonempty(r.t_star_exact[i], join_path(path, what));
  }

  /// V restricted to one box edge (a fixed x or y) as a Bernstein polynomial in (s, t), s the
  /// free coordinate over [lo, hi], t over [0, 1]; coefficients enclose the exact ones.
  BernsteinPoly<Interval> edge_poly(bool fixed_is_x, const Rational& fixed, const Rational& lo, const Rational& hi) const {
    const Robot& r = scene_.robot;
    std::map<std::pair<int, int>, Rational> coeff;  // (exponent of s, exponent of t) -> exact coefficient
    auto add2 = [&](const ImplicitPoly2& p, int blend_side) {
      for (const auto& m : p.terms) {
        const int es = fixed_is_x ? m.j : m.i;
        const Rational c = m.c * ipow(fixed, fixed_is_x ? m.i : m.j);
        if (blend_side == 0) {  // (1 - t) P1
          coeff[{es, 0}] += c;
          coeff[{es, 1}] -= c;
        } else {  // t P2
          coeff[{es, 1}] += c;
        }
      }
    };
    if (r.kind == RobotKind::ImplicitBlend) {
      add2(r.polys[0], 0);
      add2(r.polys[1], 1);
    } else {
      for (const auto& m : r.poly.terms) {
        const int es = fixed_is_x ? m.j : m.i;
        coeff[{es, m.k}] += m.c * ipow(fixed, fixed_is_x ? m.i : m.j);
      }
    }
    std::vector<MonomialTerm<Interval>> terms;
    for (const auto& [e, c] : coeff) terms.push_back(MonomialTerm<Interval>{{e.first, e.second}, Interval(c)});
    if (terms.empty()) terms.push_back(MonomialTerm<Interval>{{0, 0}, Interval(0)});
    return BernsteinPoly<Interval>::from_monomials({0, 1}, {{lo, hi}, {Rational(0), Rational(1)}}, terms);
  }

  /// Certifies V > 0 on the four edges of the box for all t in [0, 1]: the Bernstein coefficients
  /// of V on a sub-box are an enclosure of its values (convex hull property), so all of them > 0
  /// proves positivity there; sub-boxes that are not proved are split, to a bounded depth.
  void prove_box_bounds_robot(const std::string& bpath) {
    const Robot& r = scene_.robot;
    const auto& b = r.box;
    struct Edge { bool fixed_is_x; Rational fixed, lo, hi; const char* name; };
    const Edge edges[4] = {{false, b[1], b[0], b[2], "y = ymin"},
                           {false, b[3], b[0], b[2], "y = ymax"},
                           {true, b[0], b[1], b[3], "x = xmin"},
                           {true, b[2], b[1], b[3], "x = xmax"}};
    constexpr int kMaxDepth = 12;
    constexpr std::size_t kMaxBoxes = 1024;  // over all four edges
    std::size_t boxes = 0;
    for (const Edge& e : edges) {
      std::vector<std::pair<BernsteinPoly<Interval>, int>> todo;
      todo.emplace_back(edge_poly(e.fixed_is_x, e.fixed, e.lo, e.hi), 0);
      while (!todo.empty()) {
        auto [p, depth] = std::move(todo.back());
        todo.pop_back();
        ++boxes;
        if (p.sign() == Sign3::Positive) continue;
        // A corner coefficient is the exact value at that corner: certainly <= 0 there means V
        // vanishes or is negative on the boundary, a counterexample rather than a failed proof.
        const auto& axes = p.axes();
        const auto& c = p.coefficients();
        for (std::size_t corner = 0; corner < (std::size_t{1} << axes.size()); ++corner) {
          std::size_t index = 0;
          for (std::size_t a = 0; a < axes.size(); ++a) {
            const auto d = static_cast<std::size_t>(axes[a].degree);
            index = index * (d + 1) + (((corner >> a) & 1U) ? d : 0);
          }
          if (index < c.size() && c[index].is_valid() && c[index].upper() <= 0) counterexample(bpath, e.name, p, corner);
        }
        if (depth >= kMaxDepth || boxes > kMaxBoxes)
          fail(bpath, std::string("cannot prove that the box bounds the robot: V(x, y, t) is not certainly > 0 on the "
                                  "edge ") +
                          e.name + " for all t in [0, 1] (Bernstein range, " + std::to_string(boxes) +
                          " sub-boxes); enlarge the box or check the polynomial");
        // Split an axis of positive degree, alternating between them with the depth.
        std::vector<std::size_t> curved;
        for (std::size_t a = 0; a < axes.size(); ++a)
          if (axes[a].degree > 0) curved.push_back(a);
        if (curved.empty())
          fail(bpath, std::string("cannot prove that the box bounds the robot: V(x, y, t) is not certainly > 0 on the edge ") +
                          e.name);
        const auto& ax = axes[curved[static_cast<std::size_t>(depth) % curved.size()]];
        auto halves = p.subdivide(ax.var, (ax.lo + ax.hi) / Rational(2));
        todo.emplace_back(std::move(halves.first), depth + 1);
        todo.emplace_back(std::move(halves.second), depth + 1);
      }
    }
    scene_.checks.push_back("box bounds the robot: V(x, y, t) > 0 on the box boundary for all t in [0, 1] "
                            "(certified by Bernstein range on " + std::to_string(boxes) + " sub-boxes)");
  }

  [[noreturn]] void counterexample(const std::string& bpath, const char* edge, const BernsteinPoly<Interval>& p,
                                   std::size_t corner) const {
    // The corner's coordinates: bit a of `corner` picks hi (1) or lo (0) of axis a.
    std::string where;
    const auto& axes = p.axes();
    for (std::size_t a = 0; a < axes.size(); ++a)
      where += std::string(where.empty() ? "" : ", ") + (axes[a].var == 0 ? "s" : "t") + " = " +
               fmt_rational(((corner >> a) & 1U) ? axes[a].hi : axes[a].lo);
    fail(bpath, std::string("the box does not bound the robot: V(x, y, t) <= 0 on the edge ") + edge + " at " +
                    (where.empty() ? "every point" : where) + " (s the free coordinate along the edge)");
  }

  /// The robot {V < 0} must have a point in the box at t: found by sampling, confirmed exactly.
  void check_nonempty(const Rational& t, const std::string& path) {
    const Robot& r = scene_.robot;
    const std::array<double, 4> box{r.box[0].to_double(), r.box[1].to_double(), r.box[2].to_double(), r.box[3].to_double()};
    constexpr int n = 64;
    const std::vector<double> grid = implicit_slice_grid(implicit_slice(r, t.to_double()), box, n);
    // The smallest sampled value strictly inside the box, then confirmed in exact arithmetic.
    double best = std::numeric_limits<double>::infinity();
    int ba = n / 2, bb = n / 2;
    for (int b = 1; b < n; ++b)
      for (int a = 1; a < n; ++a) {
        const double v = grid[static_cast<std::size_t>(b * (n + 1) + a)];
        if (v < best) best = v, ba = a, bb = b;
      }
    const double bx = box[0] + (box[2] - box[0]) * ba / n, by = box[1] + (box[3] - box[1]) * bb / n;
    const Rational v = implicit_value_exact(r, Rational(bx), Rational(by), t);
    if (v.sign() >= 0)
      fail(path, "the robot is empty at t = " + fmt_rational(t) + ": no point of the box with V(x, y, t) < 0 (smallest value " +
                     fmt_double(v.to_double()) + " on a " + std::to_string(n - 1) + "x" + std::to_string(n - 1) + " grid)");
    scene_.checks.push_back("robot non-empty at t = " + fmt_rational(t) + ": V(" + fmt_double(bx) + ", " + fmt_double(by) +
                            ", t) = " + fmt_double(v.to_double()) + " < 0 (exact)");
  }

  std::string file_;
  SceneReadOptions options_;
  Scene scene_;
  long long work_ = 0;
};

}  // namespace

Scene parse_scene(const std::string& text, const std::string& name, const SceneReadOptions& options) {
  SceneReader reader(name, options);
  return reader.read(text);
}

Scene read_scene(const std::string& path, const SceneReadOptions& options) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "$", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw SceneError(path, "$", "cannot read the file");
  return parse_scene(ss.str(), path, options);
}

// ---------------------------------------------------------------------------------------------
// Writing.

namespace {

using ojson = nlohmann::ordered_json;

ojson number_json(const Rational& q) {
  const double d = q.to_double();
  if (std::isfinite(d) && Rational(d) == q) {
    if (d == std::floor(d) && std::abs(d) < 9007199254740992.0) return ojson(static_cast<std::int64_t>(d));
    return ojson(d);
  }
  return ojson(q.str());
}

ojson numbers_json(const std::vector<Rational>& v) {
  ojson a = ojson::array();
  for (const auto& q : v) a.push_back(number_json(q));
  return a;
}

ojson point_json(const RPoint& p) { return ojson::array({number_json(p[0]), number_json(p[1])}); }

ojson curve_json(const NurbsCurve& c) {
  ojson o = ojson::object();
  o["degree"] = c.degree();
  o["knots"] = numbers_json(c.knots());
  ojson pts = ojson::array();
  for (const auto& p : c.points()) pts.push_back(point_json(p));
  o["points"] = std::move(pts);
  const auto& w = c.weights();
  if (std::any_of(w.begin(), w.end(), [](const Rational& x) { return x != Rational(1); })) o["weights"] = numbers_json(w);
  o["closed"] = c.closed();
  return o;
}

ojson surface_json(const NurbsSurface& s) {
  ojson o = ojson::object();
  o["degree"] = ojson::array({s.degree()[0], s.degree()[1]});
  o["knots"] = ojson::array({numbers_json(s.knots()[0]), numbers_json(s.knots()[1])});
  ojson rows = ojson::array();
  for (const auto& row : s.points()) {
    ojson r = ojson::array();
    for (const auto& p : row) r.push_back(point_json(p));
    rows.push_back(std::move(r));
  }
  o["points"] = std::move(rows);
  bool rational = false;
  for (const auto& row : s.weights())
    for (const auto& w : row) rational = rational || w != Rational(1);
  if (rational) {
    ojson w = ojson::array();
    for (const auto& row : s.weights()) w.push_back(numbers_json(row));
    o["weights"] = std::move(w);
  }
  return o;
}

ojson poly2_json(const ImplicitPoly2& p) {
  ojson m = ojson::array();
  for (const auto& t : p.terms) m.push_back(ojson::array({t.i, t.j, number_json(t.c)}));
  return ojson::object({{"monomials", m}});
}
ojson poly3_json(const ImplicitPoly3& p) {
  ojson m = ojson::array();
  for (const auto& t : p.terms) m.push_back(ojson::array({t.i, t.j, t.k, number_json(t.c)}));
  return ojson::object({{"monomials", m}});
}

ojson configuration_json(const Configuration& c) {
  ojson o = ojson::object();
  o["x"] = number_json(Rational(c.x));
  o["y"] = number_json(Rational(c.y));
  o["theta"] = number_json(Rational(c.theta));
  o["t"] = number_json(Rational(c.t));
  return o;
}

/// Compact pretty-printing: a value goes on one line when that line stays short, else its
/// elements go one per line (so a point list is one point per line).
std::string inline_form(const ojson& j) {
  if (j.is_array()) {
    std::string s = "[";
    for (std::size_t i = 0; i < j.size(); ++i) s += (i ? ", " : "") + inline_form(j[i]);
    return s + "]";
  }
  if (j.is_object()) {
    std::string s = "{";
    bool first = true;
    for (auto it = j.begin(); it != j.end(); ++it) {
      s += (first ? "" : ", ") + ojson(it.key()).dump() + ": " + inline_form(it.value());
      first = false;
    }
    return s + "}";
  }
  return j.dump();
}

void emit(const ojson& j, std::size_t indent, std::string& out) {
  std::string in = inline_form(j);
  if (!j.is_structured() || indent + in.size() <= 100 || j.empty()) {
    out += in;
    return;
  }
  const std::string pad(indent + 2, ' ');
  const bool flat = j.is_array() && std::none_of(j.begin(), j.end(), [](const ojson& e) { return e.is_structured(); });
  if (flat) {
    // A long list of numbers (a knot vector): packed into lines of about 100 characters.
    out += "[\n" + pad;
    std::size_t col = pad.size();
    for (std::size_t i = 0; i < j.size(); ++i) {
      const std::string item = j[i].dump() + (i + 1 < j.size() ? "," : "");
      if (col > pad.size() && col + 1 + item.size() > 100) {
        out += "\n" + pad;
        col = pad.size();
      } else if (col > pad.size()) {
        out += " ";
        ++col;
      }
      out += item;
      col += item.size();
    }
    out += "\n" + std::string(indent, ' ') + "]";
    return;
  }
  if (j.is_array()) {
    out += "[\n";
    for (std::size_t i = 0; i < j.size(); ++i) {
      out += pad;
      emit(j[i], indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(indent, ' ') + "]";
  } else {
    out += "{\n";
    std::size_t i = 0;
    for (auto it = j.begin(); it != j.end(); ++it, ++i) {
      out += pad + ojson(it.key()).dump() + ": ";
      emit(it.value(), indent + 2, out);
      out += i + 1 < j.size() ? ",\n" : "\n";
    }
    out += std::string(indent, ' ') + "}";
  }
}

}  // namespace

std::string write_scene(const Scene& scene) {
  ojson doc = ojson::object();
  doc["format"] = "kcontact-scene/1";
  if (scene.description.size() == 1) {
    doc["description"] = scene.description.front();
  } else if (!scene.description.empty()) {
    doc["description"] = scene.description;
  }
  const Robot& r = scene.robot;
  ojson robot = ojson::object();
  robot["kind"] = to_string(r.kind);
  switch (r.kind) {
    case RobotKind::ParametricBlend: {
      ojson cs = ojson::array();
      for (const auto& c : r.curves) cs.push_back(curve_json(c));
      robot["curves"] = std::move(cs);
      break;
    }
    case RobotKind::ParametricSurface: robot["surface"] = surface_json(r.surface); break;
    case RobotKind::ImplicitBlend: {
      ojson ps = ojson::array();
      for (const auto& p : r.polys) ps.push_back(poly2_json(p));
      robot["polys"] = std::move(ps);
      robot["box"] = numbers_json({r.box.begin(), r.box.end()});
      break;
    }
    case RobotKind::ImplicitVolume:
      robot["poly"] = poly3_json(r.poly);
      robot["box"] = numbers_json({r.box.begin(), r.box.end()});
      break;
  }
  if (r.t_star.size() == 1) {
    robot["t_star"] = number_json(t_star_exact_at(r, 0));
  } else {
    ojson ts = ojson::array();
    for (std::size_t i = 0; i < r.t_star.size(); ++i) ts.push_back(number_json(t_star_exact_at(r, i)));
    robot["t_star"] = std::move(ts);
  }
  doc["robot"] = std::move(robot);
  ojson obs = ojson::array();
  for (const auto& c : scene.obstacles) obs.push_back(curve_json(c));
  doc["obstacles"] = std::move(obs);
  if (scene.start) doc["start"] = configuration_json(*scene.start);
  if (scene.goal) doc["goal"] = configuration_json(*scene.goal);
  std::string out;
  emit(doc, 0, out);
  out += "\n";
  return out;
}

// ---------------------------------------------------------------------------------------------
// Summary.

namespace {

std::string fmt_box(const std::array<double, 4>& b) {
  return "[" + fmt_double(b[0]) + ", " + fmt_double(b[1]) + ", " + fmt_double(b[2]) + ", " + fmt_double(b[3]) + "]";
}

std::string curve_line(const NurbsCurve& c) {
  std::string s = "degree " + std::to_string(c.degree()) + ", " + std::to_string(c.points().size()) + " control points, " +
                  (c.is_rational() ? "rational" : "polynomial") + ", " + std::to_string(c.breakpoints().size() + 1) +
                  " Bezier pieces, domain [" + fmt_rational(c.domain_lo()) + ", " + fmt_rational(c.domain_hi()) + "], ";
  if (c.closed()) {
    const double a = c.signed_area();
    s += "closed, signed area " + fmt_double(a) + (a > 0 ? " (CCW)" : " (CW)");
  } else {
    s += "open (solid on the left of the direction of travel)";
  }
  return s + ", control box " + fmt_box(c.bounding_box());
}

std::string poly_degrees(const std::vector<int>& max_exp, const char* names) {
  std::string s;
  for (std::size_t v = 0; v < max_exp.size(); ++v)
    s += std::string(v ? ", " : "") + names[v] + "^" + std::to_string(max_exp[v]);
  return s;
}

std::string fmt_config(const Configuration& c) {
  return "(x, y, theta, t) = (" + fmt_double(c.x) + ", " + fmt_double(c.y) + ", " + fmt_double(c.theta) + ", " +
         fmt_double(c.t) + ")";
}

}  // namespace

std::string scene_summary(const Scene& scene) {
  std::ostringstream o;
  const Robot& r = scene.robot;
  if (!scene.source.empty()) o << "scene: " << scene.source << "\n";
  for (const auto& d : scene.description) o << "  " << printable(d, 2000) << "\n";
  o << "robot: " << to_string(r.kind) << "\n";
  switch (r.kind) {
    case RobotKind::ParametricBlend:
      for (std::size_t i = 0; i < r.curves.size(); ++i)
        o << "  curves[" << i << "] (t = " << i << "): " << curve_line(r.curves[i]) << "\n";
      if (r.curves.size() == 2 && equal_curves(r.curves[0], r.curves[1])) o << "  rigid: the two curves are identical\n";
      break;
    case RobotKind::ParametricSurface: {
      const auto& s = r.surface;
      const auto dom = s.domain();
      o << "  surface: degree [" << s.degree()[0] << ", " << s.degree()[1] << "], " << s.points().size() << " x "
        << (s.points().empty() ? 0 : s.points()[0].size()) << " control points, domain u in [" << fmt_rational(dom[0])
        << ", " << fmt_rational(dom[1]) << "], t in [" << fmt_rational(dom[2]) << ", " << fmt_rational(dom[3]) << "]\n";
      for (double t : {0.0, 1.0}) o << "  boundary at t = " << t << ": " << curve_line(robot_curve_at(r, t)) << "\n";
      break;
    }
    case RobotKind::ImplicitBlend:
    case RobotKind::ImplicitVolume: {
      if (r.kind == RobotKind::ImplicitBlend) {
        for (std::size_t i = 0; i < r.polys.size(); ++i) {
          std::vector<int> e(2, 0);
          for (const auto& t : r.polys[i].terms) e = {std::max(e[0], t.i), std::max(e[1], t.j)};
          o << "  polys[" << i << "] (t = " << i << "): " << r.polys[i].terms.size() << " monomials, degrees "
            << poly_degrees(e, "xy") << "\n";
        }
      } else {
        std::vector<int> e(3, 0);
        for (const auto& t : r.poly.terms) e = {std::max(e[0], t.i), std::max(e[1], t.j), std::max(e[2], t.k)};
        o << "  poly: " << r.poly.terms.size() << " monomials, degrees " << poly_degrees(e, "xyt") << "\n";
      }
      o << "  box: [" << fmt_rational(r.box[0]) << ", " << fmt_rational(r.box[1]) << ", " << fmt_rational(r.box[2]) << ", "
        << fmt_rational(r.box[3]) << "] (interior where V(x, y, t) < 0)\n";
      break;
    }
  }
  o << "t_star:";
  for (std::size_t i = 0; i < r.t_star.size(); ++i) o << (i ? ", " : " ") << fmt_rational(t_star_exact_at(r, i));
  o << "\n";
  o << "obstacles: " << scene.obstacles.size() << "\n";
  for (std::size_t i = 0; i < scene.obstacles.size(); ++i) {
    const auto& c = scene.obstacles[i];
    std::string role;
    if (c.closed()) role = c.signed_area() > 0 ? " [solid blob]" : " [wall around the free space]";
    o << "  obstacles[" << i << "]: " << curve_line(c) << role << "\n";
  }
  if (scene.start) o << "start: " << fmt_config(*scene.start) << "\n";
  if (scene.goal) o << "goal: " << fmt_config(*scene.goal) << "\n";
  if (!scene.checks.empty()) {
    o << "certified:\n";
    for (const auto& c : scene.checks) o << "  " << c << "\n";
  }
  if (!scene.notes.empty()) {
    o << "notes:\n";
    for (const auto& n : scene.notes) o << "  " << n << "\n";
  }
  return o.str();
}

}  // namespace kc
