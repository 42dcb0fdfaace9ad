#include "kcontact/app/system_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <utility>

namespace kc {

namespace {

using json = nlohmann::json;
using ojson = nlohmann::ordered_json;

// Values beyond this would overflow the constraint arithmetic (products of several of them).
const Rational kSystemMaxMagnitude = Rational::parse("1e150");

struct Reader {
  std::string file;
  [[noreturn]] void fail(const std::string& path, const std::string& msg) const { throw SceneError(file, path, msg); }

  const json& field(const json& obj, const std::string& path, const char* key) const {
    if (!obj.is_object()) fail(path, "expected an object");
    auto it = obj.find(key);
    if (it == obj.end()) fail(path, std::string("missing field \"") + key + "\"");
    return *it;
  }

  Rational rational(const json& v, const std::string& path) const {
    try {
      if (v.is_string()) return Rational::parse(v.get<std::string>());
      if (v.is_number_integer()) return Rational(static_cast<long>(v.get<long long>()));
      if (v.is_number_float()) {
        double d = v.get<double>();
        if (!std::isfinite(d)) fail(path, "not a finite number");
        return Rational(d);
      }
    } catch (const DomainError& e) {
      fail(path, e.what());
    }
    fail(path, "expected an exact rational: a string such as \"3/4\" or \"0.1\", or a number");
  }
};

}  // namespace

PolySystem<Rational> parse_system(const std::string& text, const std::string& name) {
  Reader rd{name};
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::parse_error& e) {
    rd.fail("", std::string("malformed JSON: ") + e.what());
  }
  if (!doc.is_object()) rd.fail("", "expected a JSON object");
  const json& fmt = rd.field(doc, "", "format");
  if (!fmt.is_string() || fmt.get<std::string>() != "kcontact-system/1")
    rd.fail("format", "unknown format " + fmt.dump() + " (expected \"kcontact-system/1\")");

  PolySystem<Rational> sys;
  const json& unk = rd.field(doc, "", "unknowns");
  if (!unk.is_array() || unk.empty()) rd.fail("unknowns", "expected a non-empty array");
  std::map<std::string, int> index;
  for (std::size_t i = 0; i < unk.size(); ++i) {
    std::string p = "unknowns[" + std::to_string(i) + "]";
    const json& nm = rd.field(unk[i], p, "name");
    if (!nm.is_string() || nm.get<std::string>().empty()) rd.fail(p + ".name", "expected a non-empty string");
    std::string n = nm.get<std::string>();
    if (index.count(n)) rd.fail(p + ".name", "unknown \"" + n + "\" is declared twice");
    const json& iv = rd.field(unk[i], p, "interval");
    if (!iv.is_array() || iv.size() != 2) rd.fail(p + ".interval", "expected [lo, hi]");
    Rational lo = rd.rational(iv[0], p + ".interval[0]"), hi = rd.rational(iv[1], p + ".interval[1]");
    if (!(lo < hi)) rd.fail(p + ".interval", "empty interval: lo = " + lo.str() + " is not below hi = " + hi.str());
    if (abs(lo) > kSystemMaxMagnitude || abs(hi) > kSystemMaxMagnitude) rd.fail(p + ".interval", "bounds beyond 1e150");
    index[n] = static_cast<int>(i);
    sys.names.push_back(n);
    sys.box.push_back({lo, hi});
  }
  const int nvar = static_cast<int>(sys.names.size());

  auto poly = [&](const json& obj, const std::string& p) {
    const json& mons = rd.field(obj, p, "monomials");
    if (!mons.is_array()) rd.fail(p + ".monomials", "expected an array of [exponents, coefficient]");
    std::vector<std::vector<int>> exps;
    std::vector<Rational> coefs;
    std::vector<int> used(nvar, 0);
    for (std::size_t m = 0; m < mons.size(); ++m) {
      std::string mp = p + ".monomials[" + std::to_string(m) + "]";
      if (!mons[m].is_array() || mons[m].size() != 2) rd.fail(mp, "expected [exponents, coefficient]");
      const json& e = mons[m][0];
      std::vector<int> ex(nvar, 0);
      if (e.is_array()) {
        if (static_cast<int>(e.size()) != nvar)
          rd.fail(mp + "[0]", "expected " + std::to_string(nvar) + " exponents (one per unknown), got " + std::to_string(e.size()));
        for (int k = 0; k < nvar; ++k) {
          if (!e[k].is_number_integer() || e[k].get<long long>() < 0 || e[k].get<long long>() > 64)
            rd.fail(mp + "[0][" + std::to_string(k) + "]", "expected an exponent in 0..64");
          ex[k] = static_cast<int>(e[k].get<long long>());
        }
      } else if (e.is_object()) {
        for (auto it = e.begin(); it != e.end(); ++it) {
          auto f = index.find(it.key());
          if (f == index.end()) rd.fail(mp + "[0]." + it.key(), "unknown variable name \"" + it.key() + "\"");
          if (!it.value().is_number_integer() || it.value().get<long long>() < 0 || it.value().get<long long>() > 64)
            rd.fail(mp + "[0]." + it.key(), "expected an exponent in 0..64");
          ex[f->second] = static_cast<int>(it.value().get<long long>());
        }
      } else {
        rd.fail(mp + "[0]", "expected an array of exponents or an object {name: exponent}");
      }
      Rational c = rd.rational(mons[m][1], mp + "[1]");
      if (abs(c) > kSystemMaxMagnitude) rd.fail(mp + "[1]", "coefficient beyond 1e150");
      for (int k = 0; k < nvar; ++k) used[k] = std::max(used[k], ex[k]);
      exps.push_back(std::move(ex));
      coefs.push_back(std::move(c));
    }
    std::vector<int> vars;
    std::vector<std::pair<Rational, Rational>> dom;
    for (int k = 0; k < nvar; ++k)
      if (used[k] > 0) {
        vars.push_back(k);
        dom.push_back(sys.box[k]);
      }
    std::vector<MonomialTerm<Rational>> terms;
    for (std::size_t m = 0; m < exps.size(); ++m) {
      MonomialTerm<Rational> t;
      for (int k : vars) t.exponents.push_back(exps[m][k]);
      t.coefficient = coefs[m];
      terms.push_back(std::move(t));
    }
    if (vars.empty()) {
      Rational c(0);
      for (const auto& t : terms) c += t.coefficient;
      return BernsteinPoly<Rational>::constant(c);
    }
    return BernsteinPoly<Rational>::from_monomials(vars, dom, terms);
  };

  const json& eqs = rd.field(doc, "", "equations");
  if (!eqs.is_array() || eqs.empty()) rd.fail("equations", "expected a non-empty array");
  if (static_cast<int>(eqs.size()) > nvar)
    rd.fail("equations", "more equations (" + std::to_string(eqs.size()) + ") than unknowns (" + std::to_string(nvar) + ")");
  if (static_cast<int>(eqs.size()) < nvar - 1)
    rd.fail("equations", std::to_string(eqs.size()) + " equations in " + std::to_string(nvar) +
                             " unknowns: only square systems (points) and one-unknown-more systems (curves) are solved");
  for (std::size_t i = 0; i < eqs.size(); ++i) sys.equations.push_back(poly(eqs[i], "equations[" + std::to_string(i) + "]"));
  if (doc.contains("conditions")) {
    const json& conds = doc["conditions"];
    if (!conds.is_array()) rd.fail("conditions", "expected an array");
    for (std::size_t i = 0; i < conds.size(); ++i) {
      std::string p = "conditions[" + std::to_string(i) + "]";
      const json& sg = rd.field(conds[i], p, "sign");
      int s = 0;
      if (sg.is_string() && sg.get<std::string>() == "positive") s = 1;
      if (sg.is_string() && sg.get<std::string>() == "negative") s = -1;
      if (s == 0) rd.fail(p + ".sign", "expected \"positive\" or \"negative\"");
      sys.conditions.push_back({poly(conds[i], p), s});
    }
  }
  return sys;
}

PolySystem<Rational> read_system(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw SceneError(path, "", "cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_system(ss.str(), path);
}

std::string roots_to_json(const PolySystem<Rational>& sys, const SolveResult& r, const std::string& kernel, bool pretty) {
  json out;
  out["format"] = "kcontact-roots/1";
  out["status"] = to_string(r.status);
  out["kernel"] = kernel;
  out["certified"] = r.certified_kernel;
  out["unknowns"] = sys.names;
  json roots = json::array();
  for (const auto& rb : r.roots) {
    json j;
    json box = json::array();
    for (const auto& b : rb.box) box.push_back({b[0], b[1]});
    j["box"] = box;
    j["status"] = to_string(rb.status);
    if (rb.value_mpfr.empty()) {
      j["value"] = rb.value;
    } else {
      j["value"] = rb.value_mpfr;
    }
    j["residual"] = rb.residual;
    if (!rb.reason.empty()) j["reason"] = rb.reason;
    roots.push_back(std::move(j));
  }
  out["roots"] = roots;
  const auto& s = r.stats;
  out["stats"] = {{"boxes", s.boxes},
                  {"excluded", {{"range", s.excluded_range}, {"condition", s.excluded_condition},
                                {"krawczyk", s.excluded_krawczyk}, {"preconditioned", s.excluded_preconditioned},
                                {"clipping", s.excluded_clipping}}},
                  {"krawczyk_polynomial", {{"tried", s.krawczyk_polys_tried}, {"decided", s.krawczyk_polys_decided}}},
                  {"reductions", s.reductions},
                  {"max_depth", s.max_depth},
                  {"seconds", s.seconds}};
  return out.dump(pretty ? 2 : -1) + "\n";
}

std::string roots_to_text(const PolySystem<Rational>& sys, const SolveResult& r, const std::string& kernel) {
  std::ostringstream os;
  os.precision(17);
  os << "status: " << to_string(r.status) << " (kernel " << kernel << (r.certified_kernel ? ", certified" : ", float build: no claims")
     << ")\n";
  os << r.roots.size() << " root box(es)\n";
  for (const auto& rb : r.roots) {
    os << "  " << to_string(rb.status) << ":";
    for (std::size_t j = 0; j < rb.value.size(); ++j) {
      os << " " << sys.names[j] << " = ";
      if (rb.value_mpfr.empty()) {
        os << rb.value[j];
      } else {
        os << rb.value_mpfr[j];
      }
    }
    os << "  (residual " << rb.residual << ")";
    if (rb.status == RootStatus::Unresolved) os << "  [" << rb.reason << "]";
    os << "\n";
  }
  const auto& s = r.stats;
  os << "boxes " << s.boxes << ", excluded: range " << s.excluded_range << ", condition " << s.excluded_condition
     << ", krawczyk " << s.excluded_krawczyk << ", preconditioned " << s.excluded_preconditioned << ", clipping " << s.excluded_clipping << "; polynomial Krawczyk tests " << s.krawczyk_polys_decided << " of "
     << s.krawczyk_polys_tried << " decided; max depth " << s.max_depth << "; ";
  os.precision(3);
  os << s.seconds << " s\n";
  return os.str();
}

namespace {

// The curve documents keep their keys in the order of the contract (format first). Doubles go out
// as JSON numbers: nlohmann prints the shortest decimal that reads back to the same
// double (at most 17 significant digits), so every point and bound round-trips exactly.
ojson box_json(const std::vector<std::array<double, 2>>& box) {
  ojson b = ojson::array();
  for (const auto& iv : box) b.push_back(ojson::array({iv[0], iv[1]}));
  return b;
}

ojson exact_box_json(const std::vector<std::pair<Rational, Rational>>& box) {
  ojson b = ojson::array();
  for (const auto& iv : box) b.push_back(ojson::array({iv.first.str(), iv.second.str()}));
  return b;
}

/// The certified flag as written: the float kernel makes no claims, whatever the solver says.
bool claim(const CurveSolveResult& r, bool certified) { return r.certified_kernel && certified; }

/// Why an item is not certified. With the float kernel the solver's own words (which may name a
/// test that passed in floating point) follow "float kernel: no claims", so that nothing reads as a proof.
std::string uncertified_reason(const CurveSolveResult& r, const std::string& reason) {
  if (!r.certified_kernel) {
    const std::string no_claims = "float kernel: no claims";
    if (reason.empty() || reason.starts_with(no_claims)) return reason.empty() ? no_claims : reason;
    return no_claims + " (in floating point: " + reason + ")";
  }
  return reason.empty() ? "not certified" : reason;
}

}  // namespace

std::string curves_to_json(const PolySystem<Rational>& sys, const CurveSolveResult& r, const std::string& kernel,
                           bool pretty) {
  ojson out;
  out["format"] = "kcontact-curves/1";
  out["kernel"] = kernel;
  out["certified_kernel"] = r.certified_kernel;
  out["status"] = to_string(r.status);
  out["unknowns"] = sys.names;
  ojson vertices = ojson::array();
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    const CurveVertex& v = r.vertices[i];
    const bool cert = claim(r, v.certified);
    vertices.push_back({{"id", i},
                        {"point", v.point},
                        {"kind", to_string(v.kind)},
                        {"certified", cert},
                        {"box", box_json(v.box)},
                        {"reason", cert ? v.reason : uncertified_reason(r, v.reason)}});
  }
  out["vertices"] = std::move(vertices);
  ojson edges = ojson::array();
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const CurveEdge& e = r.edges[i];
    const bool cert = claim(r, e.certified);
    ojson j = {{"id", i},         {"from", e.from},     {"to", e.to},          {"closed", e.closed},
              {"certified", cert}, {"length", e.length}, {"samples", e.samples}};
    if (!cert) j["reason"] = uncertified_reason(r, e.reason);
    edges.push_back(std::move(j));
  }
  out["edges"] = std::move(edges);
  ojson regions = ojson::array();
  for (const auto& b : r.degenerate_regions) regions.push_back(box_json(b));
  out["degenerate_regions"] = std::move(regions);
  ojson singular = ojson::array();
  for (const auto& b : r.singular_curve_regions) singular.push_back(box_json(b));
  out["singular_curve_regions"] = std::move(singular);
  out["limit_reached"] = r.limit_reached;
  const CurveSolveStats& s = r.stats;
  out["stats"] = {{"boxes", s.boxes},
                  {"excluded_range", s.excluded_range},
                  {"excluded_condition", s.excluded_condition},
                  {"excluded_preconditioned", s.excluded_preconditioned},
                  {"excluded_region", s.excluded_region},
                  {"no_loop_empty", s.no_loop_empty},
                  {"no_loop_polys_tried", s.no_loop_polys_tried},
                  {"no_loop_polys_proved", s.no_loop_polys_proved},
                  {"no_loop_hulls_tried", s.no_loop_hulls_tried},
                  {"no_loop_hulls_proved", s.no_loop_hulls_proved},
                  {"arcs", s.arcs},
                  {"singular_leaves", s.singular_leaves},
                  {"degenerate_leaves", s.degenerate_leaves},
                  {"singular_curve_probes", s.singular_curve_probes},
                  {"singular_curve_leaves", s.singular_curve_leaves},
                  {"splits", s.splits},
                  {"rejected_planes", s.rejected_planes},
                  {"face_solves", s.face_solves},
                  {"face_boxes", s.face_boxes},
                  {"krawczyk_polys_tried", s.krawczyk_polys_tried},
                  {"krawczyk_polys_decided", s.krawczyk_polys_decided},
                  {"work", s.work},
                  {"work_per_box", s.work_per_box},
                  {"samples", s.samples},
                  {"length", s.length},
                  {"certified_length", r.certified_kernel ? s.certified_length : 0.0},
                  {"max_depth", s.max_depth},
                  {"seconds", s.seconds}};
  return out.dump(pretty ? 2 : -1) + "\n";
}

std::string curves_to_text(const PolySystem<Rational>& sys, const CurveSolveResult& r, const std::string& kernel) {
  std::ostringstream os;
  os.precision(6);
  os << "status: " << to_string(r.status) << " (kernel " << kernel
     << (r.certified_kernel ? ", certified" : ", float build: no claims") << ")"
     << (r.limit_reached ? "; a limit stopped the solve: what is listed is still true, but maybe not all" : "")
     << "\n";
  os << "curve of " << sys.equations.size() << " equation(s) in " << sys.names.size() << " unknowns (";
  for (std::size_t j = 0; j < sys.names.size(); ++j) os << (j ? ", " : "") << sys.names[j];
  os << ")\n";
  // Vertices by kind, in order of first appearance.
  std::vector<std::pair<std::string, std::pair<std::size_t, std::size_t>>> kinds;  // kind, (all, certified)
  for (const CurveVertex& v : r.vertices) {
    const std::string k = to_string(v.kind);
    auto it = kinds.begin();
    while (it != kinds.end() && it->first != k) ++it;
    if (it == kinds.end()) it = kinds.insert(kinds.end(), {k, {0, 0}});
    ++it->second.first;
    if (claim(r, v.certified)) ++it->second.second;
  }
  os << r.vertices.size() << " vertex(es)";
  for (std::size_t i = 0; i < kinds.size(); ++i) {
    os << (i ? ", " : ": ") << kinds[i].second.first << " " << kinds[i].first;
    // Only boundary points are ever proved points.
    if (kinds[i].first == to_string(CurveVertexKind::DomainBoundary) ||
        kinds[i].first == to_string(CurveVertexKind::ConditionBoundary))
      os << " (" << kinds[i].second.second << " certified)";
  }
  os << "\n";
  std::size_t certified = 0, closed = 0, samples = 0;
  double length = 0, certified_length = 0;
  for (const CurveEdge& e : r.edges) {
    const bool c = claim(r, e.certified);
    certified += c ? 1 : 0;
    closed += e.closed ? 1 : 0;
    samples += e.samples.size();
    length += e.length;
    if (c) certified_length += e.length;
  }
  os << r.edges.size() << " edge(s): " << certified << " certified, " << r.edges.size() - certified
     << " uncertified; " << closed << " closed loop(s); " << samples << " samples\n";
  os << "length " << length << " (certified " << certified_length << ")\n";
  // The places where something is undecided, at most kListed lines each.
  constexpr std::size_t kListed = 20;
  auto put_box = [&](const std::vector<std::array<double, 2>>& b) {
    for (std::size_t j = 0; j < b.size(); ++j)
      os << " " << (j < sys.names.size() ? sys.names[j] : "?") << " in [" << b[j][0] << ", " << b[j][1] << "]";
  };
  std::size_t listed = 0, more = 0;
  for (std::size_t i = 0; i < r.edges.size(); ++i) {
    const CurveEdge& e = r.edges[i];
    if (claim(r, e.certified) || !r.certified_kernel) continue;
    if (++listed > kListed) {
      ++more;
      continue;
    }
    os << "  edge " << i << " uncertified: " << uncertified_reason(r, e.reason) << "\n";
  }
  if (more) os << "  ... and " << more << " more uncertified edge(s)\n";
  listed = more = 0;
  for (std::size_t i = 0; i < r.vertices.size(); ++i) {
    const CurveVertex& v = r.vertices[i];
    const bool trouble = v.kind == CurveVertexKind::Singular || v.kind == CurveVertexKind::Unresolved ||
                         v.kind == CurveVertexKind::Isolated || v.kind == CurveVertexKind::Budget ||
                         v.kind == CurveVertexKind::Degenerate;
    if (!trouble && (claim(r, v.certified) || !r.certified_kernel || v.kind == CurveVertexKind::LoopPoint)) continue;
    if (++listed > kListed) {
      ++more;
      continue;
    }
    os << "  vertex " << i << " " << to_string(v.kind) << ":";
    put_box(v.box);
    if (!v.reason.empty()) os << "  [" << v.reason << "]";
    os << "\n";
  }
  if (more) os << "  ... and " << more << " more vertex(es)\n";
  os << r.degenerate_regions.size() << " degenerate region(s)";
  if (!r.degenerate_regions.empty()) os << " (part of the solution set is not a curve)";
  os << "\n";
  for (std::size_t i = 0; i < r.degenerate_regions.size() && i < kListed; ++i) {
    os << " ";
    put_box(r.degenerate_regions[i]);
    os << "\n";
  }
  if (r.degenerate_regions.size() > kListed) os << "  ... and " << r.degenerate_regions.size() - kListed << " more\n";
  if (!r.singular_curve_regions.empty()) {
    os << r.singular_curve_regions.size()
       << " singular-curve region(s) (the equations meet tangentially along a curve; numerical probe, not certified)\n";
    for (std::size_t i = 0; i < r.singular_curve_regions.size() && i < kListed; ++i) {
      os << " ";
      put_box(r.singular_curve_regions[i]);
      os << "\n";
    }
    if (r.singular_curve_regions.size() > kListed)
      os << "  ... and " << r.singular_curve_regions.size() - kListed << " more\n";
  }
  const CurveSolveStats& s = r.stats;
  os << "boxes " << s.boxes << " (" << s.arcs << " arc, " << s.no_loop_empty << " empty, excluded: range "
     << s.excluded_range << ", condition " << s.excluded_condition << ", preconditioned " << s.excluded_preconditioned
     << ", region " << s.excluded_region << "; singular " << s.singular_leaves << ", degenerate " << s.degenerate_leaves << "); splits " << s.splits
     << ", rejected planes " << s.rejected_planes << "; face solves " << s.face_solves << " (" << s.face_boxes
     << " boxes, polynomial Krawczyk tests " << s.krawczyk_polys_decided << " of " << s.krawczyk_polys_tried
     << " decided); polynomial no-loop tests " << s.no_loop_polys_proved << " of " << s.no_loop_polys_tried
     << " passed; zero-hull rounds " << s.no_loop_hulls_tried << " (" << s.no_loop_hulls_proved
     << " boxes proved); max depth " << s.max_depth << "; ";
  os.precision(3);
  os << s.seconds << " s\n";
  return os.str();
}

std::string certificate_to_json(const PolySystem<Rational>& sys, const CurveSolveResult& r, bool pretty) {
  ojson out;
  out["format"] = "kcontact-curve-certificate/0";
  out["certified_kernel"] = r.certified_kernel;
  out["status"] = to_string(r.status);
  out["unknowns"] = sys.names;
  out["domain"] = exact_box_json(sys.box);
  const CurveCertificate& c = r.certificate;
  ojson nodes = ojson::array();
  for (std::size_t i = 0; i < c.nodes.size(); ++i) {
    const CurveCertNode& n = c.nodes[i];
    ojson j = {{"id", i},
              {"box", exact_box_json(n.box)},
              {"parent", n.parent},
              {"children", ojson::array({n.children[0], n.children[1]})},
              {"split_var", n.split_var},
              {"split_at", n.split_var >= 0 ? ojson(n.split_at.str()) : ojson(nullptr)},
              {"leaf", to_string(n.leaf)},
              {"detail", n.detail},
              {"direction", n.direction},
              {"points", n.points}};
    if (!n.no_loop_box.empty()) j["no_loop_box"] = exact_box_json(n.no_loop_box);
    nodes.push_back(std::move(j));
  }
  out["nodes"] = std::move(nodes);
  ojson points = ojson::array();
  for (std::size_t i = 0; i < c.points.size(); ++i) {
    const CurvePointCert& p = c.points[i];
    const bool cert = claim(r, p.certified);
    ojson j = {{"id", i},      {"var", p.var},         {"value", p.value.str()}, {"box", box_json(p.box)},
              {"point", p.point}, {"certified", cert}, {"reason", cert ? p.reason : uncertified_reason(r, p.reason)}};
    points.push_back(std::move(j));
  }
  out["points"] = std::move(points);
  // Which leaves prove which edge (CurveEdge::boxes, node ids).
  ojson edges = ojson::array();
  for (std::size_t i = 0; i < r.edges.size(); ++i)
    edges.push_back({{"id", i}, {"certified", claim(r, r.edges[i].certified)}, {"boxes", r.edges[i].boxes}});
  out["edges"] = std::move(edges);
  return out.dump(pretty ? 2 : -1) + "\n";
}

}  // namespace kc
