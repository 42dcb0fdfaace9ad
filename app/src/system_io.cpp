#include "kcontact/app/system_io.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace kc {

namespace {

using json = nlohmann::json;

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
     << ", krawczyk " << s.excluded_krawczyk << ", preconditioned " << s.excluded_preconditioned << ", clipping " << s.excluded_clipping << "; max depth " << s.max_depth << "; ";
  os.precision(3);
  os << s.seconds << " s\n";
  return os.str();
}

}  // namespace kc
