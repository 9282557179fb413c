#include "framework/jsonl/problem_json.hpp"

#include <charconv>
#include <cmath>
#include <cstdint>
#include <limits>
#include <nlohmann/json.hpp>

#include "framework/core/error.hpp"

namespace wb {
namespace {

using json = nlohmann::ordered_json;

double Number(const json& v, const std::string& where) {
  if (!v.is_number()) throw InputError("expected a number", where);
  const double x = v.get<double>();
  if (!std::isfinite(x)) throw InputError("number is not finite", where);
  return x;
}

template <int N>
Eigen::Matrix<double, N, 1> Vector(const json& v, const std::string& where) {
  if (!v.is_array() || v.size() != N) {
    throw InputError("expected an array of " + std::to_string(N) + " numbers", where);
  }
  Eigen::Matrix<double, N, 1> out;
  for (int k = 0; k < N; ++k)
    out(k) = Number(v[static_cast<size_t>(k)], where + "[" + std::to_string(k) + "]");
  return out;
}

Matrix3d Inertia(const json& v, const std::string& where) {
  Matrix3d out;
  if (v.is_array() && v.size() == 3 && v[0].is_array()) {
    for (int a = 0; a < 3; ++a)
      out.row(a) =
          Vector<3>(v[static_cast<size_t>(a)], where + "[" + std::to_string(a) + "]").transpose();
  } else if (v.is_array() && v.size() == 9) {
    const auto flat = Vector<9>(v, where);
    for (int a = 0; a < 3; ++a) out.row(a) = flat.segment<3>(3 * a).transpose();
  } else {
    throw InputError("expected a 3x3 matrix ([[..],[..],[..]] or 9 numbers)", where);
  }
  return out;
}

void RejectUnknownKeys(const json& obj, std::initializer_list<const char*> known,
                       const std::string& where) {
  for (const auto& item : obj.items()) {
    bool found = false;
    for (const char* k : known) found = found || item.key() == k;
    if (!found) {
      std::string list;
      for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
      throw InputError("unknown key '" + item.key() + "'", where, "known: " + list);
    }
  }
}

json VectorJson(const Eigen::Ref<const Eigen::VectorXd>& v) {
  json a = json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k)
    a.push_back(std::isfinite(v(k)) ? json(v(k)) : json(nullptr));
  return a;
}

json Real(double x) { return std::isfinite(x) ? json(x) : json(nullptr); }

void AppendNumber(double x, std::string* out) {
  char buf[32];
  const auto res = std::to_chars(buf, buf + sizeof buf, x);  // shortest round-trip form
  out->append(buf, res.ptr);
}

template <class V>
void AppendArray(const V& v, std::string* out) {
  out->push_back('[');
  for (Eigen::Index k = 0; k < v.size(); ++k) {
    if (k > 0) out->append(", ");
    AppendNumber(v(k), out);
  }
  out->push_back(']');
}

/// Python's json module writes NaN, Infinity and -Infinity, which are not JSON: they become null
/// (outside strings), and `*replaced` says whether any was found.
std::string ReplaceNonFiniteLiterals(const std::string& text, bool* replaced) {
  *replaced = false;
  if (text.find("NaN") == std::string::npos && text.find("Infinity") == std::string::npos) {
    return text;
  }
  std::string out;
  out.reserve(text.size());
  bool in_string = false;
  for (std::size_t k = 0; k < text.size(); ++k) {
    const char c = text[k];
    if (in_string) {
      out.push_back(c);
      if (c == '\\' && k + 1 < text.size()) {
        out.push_back(text[++k]);
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') in_string = true;
    bool matched = false;
    for (const char* literal : {"-Infinity", "Infinity", "NaN"}) {
      if (text.compare(k, std::char_traits<char>::length(literal), literal) == 0) {
        out.append("null");
        k += std::char_traits<char>::length(literal) - 1;
        *replaced = matched = true;
        break;
      }
    }
    if (!matched) out.push_back(c);
  }
  return out;
}

}  // namespace

void ParseProblemLine(const std::string& text, ProblemLine* line) {
  json doc;
  try {
    doc = nlohmann::ordered_json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, or out_of_range on overflow
    throw InputError(std::string("malformed JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError("expected a JSON object");
  ProblemLine& out = *line;
  out.id_json = doc.contains("id") ? doc["id"].dump() : "null";
  RejectUnknownKeys(doc, {"id", "effectors", "object"}, "");
  if (!doc.contains("effectors")) throw InputError("missing key", "effectors");
  const json& effectors = doc["effectors"];
  if (!effectors.is_array() || effectors.empty()) {
    throw InputError("expected a non-empty array of effectors", "effectors");
  }
  const auto n = static_cast<Eigen::Index>(effectors.size());
  Problem& p = out.problem;
  p.Resize(n);
  int with_mass = 0;
  int with_inertia = 0;
  int with_acc = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const std::string where = "effectors[" + std::to_string(i) + "]";
    const json& e = effectors[static_cast<size_t>(i)];
    if (!e.is_object()) throw InputError("expected an object", where);
    RejectUnknownKeys(
        e, {"position", "force", "torque", "mass", "rotational_inertia", "commanded_acceleration"},
        where);
    if (!e.contains("position")) throw InputError("missing key", where + ".position");
    if (!e.contains("force")) throw InputError("missing key", where + ".force");
    p.r.col(i) = Vector<3>(e["position"], where + ".position");
    p.h.col(i).head<3>() = Vector<3>(e["force"], where + ".force");
    if (e.contains("torque")) p.h.col(i).tail<3>() = Vector<3>(e["torque"], where + ".torque");
    if (e.contains("mass")) {
      if (with_mass == 0) p.mass.setZero(n);
      p.mass(i) = Number(e["mass"], where + ".mass");
      ++with_mass;
    }
    if (e.contains("rotational_inertia")) {
      if (with_inertia == 0) p.rotational_inertia.setZero(3, 3 * n);
      p.rotational_inertia.block<3, 3>(0, 3 * i) =
          Inertia(e["rotational_inertia"], where + ".rotational_inertia");
      ++with_inertia;
    }
    if (e.contains("commanded_acceleration")) {
      if (with_acc == 0) p.commanded_acceleration.setZero(6, n);
      p.commanded_acceleration.col(i) =
          Vector<6>(e["commanded_acceleration"], where + ".commanded_acceleration");
      ++with_acc;
    }
  }
  const auto all_or_none = [n](int count, const char* key) {
    if (count != 0 && count != n) {
      throw InputError(std::string("'") + key + "' is given for " + std::to_string(count) + " of " +
                           std::to_string(n) + " effectors",
                       "effectors", "give it for every effector or none");
    }
  };
  all_or_none(with_mass, "mass");
  all_or_none(with_inertia, "rotational_inertia");
  all_or_none(with_acc, "commanded_acceleration");
  if (doc.contains("object")) {
    const json& o = doc["object"];
    if (!o.is_object()) throw InputError("expected an object", "object");
    RejectUnknownKeys(o, {"linear_velocity", "angular_velocity"}, "object");
    if (o.contains("linear_velocity")) {
      p.linear_velocity = Vector<3>(o["linear_velocity"], "object.linear_velocity");
      p.has_twist = true;
    }
    if (o.contains("angular_velocity")) {
      p.angular_velocity = Vector<3>(o["angular_velocity"], "object.angular_velocity");
      p.has_twist = true;
    }
  }
}

std::string FormatResultLine(const std::string& id_json, const std::string& method_id,
                             const Problem& p, const Decomposition& d, const SampleMeasures& m,
                             long long solve_ns) {
  json out;
  out["id"] = json::parse(id_json);
  out["method"] = method_id;
  out["status"] = StatusName(d.status);
  if (!d.message.empty()) out["message"] = d.message;  // also notes on ok results
  if (d.status == Status::kOk) {
    json man = json::array();
    json inr = json::array();
    for (Eigen::Index i = 0; i < p.n(); ++i) {
      man.push_back(VectorJson(d.h_M.col(i)));
      inr.push_back(VectorJson(d.h_I.col(i)));
    }
    out["manipulation"] = man;
    out["internal"] = inr;
    out["F_I"] = Real(m.F_I);
    out["T_I"] = Real(m.T_I);
    if (d.has_own_disagreement) {  // the method's own F_I, T_I above; eq. 28 of h − h_M here
      out["F_I_nullspace"] = Real(m.F_I_nullspace);
      out["T_I_nullspace"] = Real(m.T_I_nullspace);
    }
    out["gamma"] = Real(m.gamma);
    out["cost"] = Real(m.cost_manipulation);
    out["plausibility_violation"] = Real(m.plausibility_violation);
    if (d.auxiliary.size() > 0) out["auxiliary"] = VectorJson(d.auxiliary);
  } else {
    out["manipulation"] = nullptr;
    out["internal"] = nullptr;
    for (const char* k : {"F_I", "T_I", "gamma", "cost", "plausibility_violation"})
      out[k] = nullptr;
  }
  out["iterations"] = d.iterations;
  if (d.backend[0] != '\0') {
    out["backend"] = d.backend;
    out["fallback"] = d.fallback;
  }
  if (d.iterations > 0) {
    out["primal_residual"] = Real(d.primal_residual);
    out["dual_residual"] = Real(d.dual_residual);
    out["duality_gap"] = Real(d.duality_gap);
  }
  out["solve_ns"] = solve_ns;
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

std::string FormatProblemLine(const std::string& id_json, const Problem& p) {
  std::string out;
  out.reserve(128 + 160 * static_cast<std::size_t>(p.n()));
  out.append("{\"id\": ").append(id_json).append(", \"effectors\": [");
  const bool masses = p.has_inertias();
  const bool accelerations = p.has_commanded_acceleration();
  for (Eigen::Index i = 0; i < p.n(); ++i) {
    if (i > 0) out.append(", ");
    out.append("{\"position\": ");
    AppendArray(p.r.col(i), &out);
    out.append(", \"force\": ");
    AppendArray(p.h.col(i).head<3>(), &out);
    out.append(", \"torque\": ");
    AppendArray(p.h.col(i).tail<3>(), &out);
    if (masses) {
      out.append(", \"mass\": ");
      AppendNumber(p.mass(i), &out);
      out.append(", \"rotational_inertia\": [");
      for (int a = 0; a < 3; ++a) {
        if (a > 0) out.append(", ");
        AppendArray(p.rotational_inertia.block<1, 3>(a, 3 * i), &out);
      }
      out.push_back(']');
    }
    if (accelerations) {
      out.append(", \"commanded_acceleration\": ");
      AppendArray(p.commanded_acceleration.col(i), &out);
    }
    out.push_back('}');
  }
  out.push_back(']');
  if (p.has_twist) {
    out.append(", \"object\": {\"linear_velocity\": ");
    AppendArray(p.linear_velocity, &out);
    out.append(", \"angular_velocity\": ");
    AppendArray(p.angular_velocity, &out);
    out.push_back('}');
  }
  out.push_back('}');
  return out;
}

namespace {

/// The first key of a result line that is not in the contract, as a failure message ("" when
/// every key is known).
std::string UnknownResultKey(const json& doc) {
  static constexpr const char* kKnown[] = {"id",
                                           "method",
                                           "status",
                                           "message",
                                           "manipulation",
                                           "internal",
                                           "F_I",
                                           "T_I",
                                           "F_I_nullspace",
                                           "T_I_nullspace",
                                           "gamma",
                                           "cost",
                                           "plausibility_violation",
                                           "auxiliary",
                                           "iterations",
                                           "backend",
                                           "fallback",
                                           "primal_residual",
                                           "dual_residual",
                                           "duality_gap",
                                           "solve_ns"};
  for (const auto& item : doc.items()) {
    bool found = false;
    for (const char* k : kKnown) found = found || item.key() == k;
    if (!found) return "unknown key '" + item.key() + "' in the answer";
  }
  return {};
}

/// Reads an ok answer's `manipulation` (n arrays of 6 finite numbers) into d->h_M; returns the
/// failure message, "" when it is well formed.
std::string ReadManipulation(const json& doc, Eigen::Index n, bool non_finite_literal,
                             Decomposition* d) {
  if (!doc.contains("manipulation")) return "an ok answer needs 'manipulation'";
  const json& man = doc["manipulation"];
  std::string shape = "'manipulation' must hold n = " + std::to_string(n) +
                      " arrays [fx, fy, fz, tx, ty, tz], one per effector";
  if (!man.is_array()) return shape;
  if (static_cast<Eigen::Index>(man.size()) != n) {
    return shape + ", got " + std::to_string(man.size());
  }
  for (Eigen::Index i = 0; i < n; ++i) {
    const json& col = man[static_cast<std::size_t>(i)];
    if (!col.is_array() || col.size() != 6) {
      return shape + ", manipulation[" + std::to_string(i) + "] is not 6 numbers";
    }
    for (int c = 0; c < 6; ++c) {
      const json& x = col[static_cast<std::size_t>(c)];
      if (x.is_null()) {
        return std::string("non-finite number in 'manipulation' (") +
               (non_finite_literal ? "NaN or Infinity" : "null") + ")";
      }
      if (!x.is_number()) return "'manipulation' holds a value that is not a number";
      const double v = x.get<double>();
      if (!std::isfinite(v)) return "non-finite number in 'manipulation' (overflow)";
      d->h_M(c, i) = v;
    }
  }
  return {};
}

/// Reads an ok answer's optional `iterations`, residuals, gap and `auxiliary`; returns the
/// failure message, "" when they are well formed.
std::string ReadSolverFields(const json& doc, Decomposition* d) {
  if (doc.contains("iterations")) {
    const json& it = doc["iterations"];
    if (!it.is_number_integer() || it.get<long long>() < 0 || it.get<long long>() > INT32_MAX) {
      return "'iterations' must be a non-negative integer";
    }
    d->iterations = static_cast<int>(it.get<long long>());
  }
  for (auto [key, field] :
       {std::pair{"primal_residual", &d->primal_residual},
        std::pair{"dual_residual", &d->dual_residual}, std::pair{"duality_gap", &d->duality_gap}}) {
    if (!doc.contains(key)) continue;
    const json& x = doc[key];
    if (x.is_null()) {
      *field = std::numeric_limits<double>::quiet_NaN();
    } else if (x.is_number()) {
      *field = x.get<double>();
    } else {
      return std::string("'") + key + "' must be a number or null";
    }
  }
  d->auxiliary.resize(0);
  if (doc.contains("auxiliary")) {
    const json& aux = doc["auxiliary"];
    if (!aux.is_array()) return "'auxiliary' must be an array of numbers";
    d->auxiliary.resize(static_cast<Eigen::Index>(aux.size()));
    for (std::size_t k = 0; k < aux.size(); ++k) {
      if (!aux[k].is_number() && !aux[k].is_null()) {
        return "'auxiliary' must be an array of numbers";
      }
      d->auxiliary(static_cast<Eigen::Index>(k)) =
          aux[k].is_null() ? std::numeric_limits<double>::quiet_NaN() : aux[k].get<double>();
    }
  }
  return {};
}

}  // namespace

bool ParseResultLine(const std::string& text, Eigen::Index n, std::string* id_json,
                     Decomposition* d, std::string* error) {
  bool non_finite_literal = false;
  json doc;
  try {
    doc = json::parse(ReplaceNonFiniteLiterals(text, &non_finite_literal));
  } catch (const nlohmann::json::exception& e) {
    *error = std::string("not a JSON line: ") + e.what();
    return false;
  }
  if (!doc.is_object()) {
    *error = "not a JSON object";
    return false;
  }
  *id_json = doc.contains("id") ? doc["id"].dump() : "null";
  d->status = Status::kOk;
  d->message.clear();
  const auto fail = [d](const std::string& why) {
    d->Fail(Status::kFailed, why);
    d->h_M.setZero();
    return true;
  };
  if (std::string why = UnknownResultKey(doc); !why.empty()) return fail(why);
  if (doc.contains("message")) {
    if (!doc["message"].is_string()) return fail("'message' must be a string");
    d->message = doc["message"].get<std::string>();
  }
  if (!doc.contains("status") || !doc["status"].is_string()) {
    return fail("the answer has no 'status' (\"ok\", \"not_applicable\" or \"failed\")");
  }
  const std::string status = doc["status"].get<std::string>();
  if (status == "not_applicable" || status == "failed") {
    d->Fail(status == "failed" ? Status::kFailed : Status::kNotApplicable,
            d->message.empty() ? "(the external method gave no message)" : d->message);
    d->h_M.setZero();
    return true;
  }
  if (status != "ok") {
    return fail("'status' is '" + status + "', not \"ok\", \"not_applicable\" or \"failed\"");
  }
  if (std::string why = ReadManipulation(doc, n, non_finite_literal, d); !why.empty()) {
    return fail(why);
  }
  if (std::string why = ReadSolverFields(doc, d); !why.empty()) return fail(why);
  return true;
}

std::string FormatErrorLine(const std::string& id_json, long long line_number,
                            const std::string& message) {
  json out;
  out["id"] = json::parse(id_json);
  out["line"] = line_number;
  out["status"] = "error";
  out["message"] = "line " + std::to_string(line_number) + ": " + message;
  return out.dump(-1, ' ', false, json::error_handler_t::replace);
}

}  // namespace wb
