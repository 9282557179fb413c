#include "framework/app/problem_json.hpp"

#include <cmath>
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
