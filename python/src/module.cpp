/// \file
/// The Python extension `wrenchbench._core` (pybind11): the method and scene catalogues,
/// decompositions of single problems and of series, the measures of Donner2018 Sec. IV, scene
/// recordings as numpy arrays and read-only queries of a results database. The package
/// `wrenchbench/__init__.py` is the public face; this file holds no policy of its own.
///
/// Array conventions: one row per effector, so positions are n × 3 and wrenches n × 6 ([f; t]),
/// as the effectors of a `bench decompose` line. A C-contiguous n × k array has the memory layout
/// of Eigen's column-major k × n matrix, so results are returned as read-only views of the
/// result object's own Eigen storage (no copy), and series are returned in buffers allocated
/// once and handed to numpy (no copy). The GIL is released around every solve, series and scene
/// recording; each Method object serialises its own calls with a mutex (a method instance keeps
/// warm-start state and is not reentrant), so distinct Method objects run in parallel threads.

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>
#include <climits>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "framework/catalog.hpp"
#include "framework/core/error.hpp"
#include "framework/core/measures.hpp"
#include "framework/results/database.hpp"
#include "framework/scene.hpp"

namespace py = pybind11;

namespace wb::python {
namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
using RealArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

// ---------------------------------------------------------------------------------------------
// Parameters and catalogues

/// Converts Python keyword arguments into the framework's parameter values. bool is tested
/// before int (a Python bool is an int); sequences become real lists.
ParamValues ToParamValues(const py::dict& kwargs) {
  ParamValues values;
  for (const auto& [key, handle] : kwargs) {
    const std::string name = py::cast<std::string>(key);
    const auto item = py::reinterpret_borrow<py::object>(handle);
    SourcedValue v;
    if (py::isinstance<py::bool_>(item)) {
      v.value = py::cast<bool>(item);
    } else if (py::isinstance<py::int_>(item)) {
      v.value = py::cast<long long>(item);
    } else if (py::isinstance<py::float_>(item)) {
      v.value = py::cast<double>(item);
    } else if (py::isinstance<py::str>(item)) {
      v.value = py::cast<std::string>(item);
    } else if (py::isinstance<py::sequence>(item) || py::isinstance<py::array>(item)) {
      try {
        v.value = py::cast<std::vector<double>>(item);
      } catch (const py::cast_error&) {
        throw InputError(
            "expected a list of real numbers, got " + py::cast<std::string>(py::repr(item)), name);
      }
    } else if (py::hasattr(item, "__float__")) {  // numpy scalars
      if (py::hasattr(item, "dtype") &&
          py::cast<std::string>(item.attr("dtype").attr("kind")) == std::string("i")) {
        v.value = py::cast<long long>(py::int_(item));
      } else {
        v.value = py::cast<double>(py::float_(item));
      }
    } else {
      throw InputError("unsupported value " + py::cast<std::string>(py::repr(item)), name,
                       "use a bool, number, string or list of numbers");
    }
    values[name] = std::move(v);
  }
  return values;
}

/// Records each parameter with its typed default and bounds (what `bench list --verbose`
/// prints as text).
class ParamRecorder final : public ParamVisitor {
 public:
  void Real(const char* name, double* value, const char* doc, const char* unit,
            const RealBounds& bounds) override {
    py::dict d = Base(name, "real", doc, unit);
    d["default"] = *value;
    d["min"] = bounds.min;
    d["max"] = bounds.max;
    d["min_open"] = bounds.min_open;
    d["max_open"] = bounds.max_open;
    params.append(d);
  }
  void Integer(const char* name, int* value, const char* doc, int min, int max) override {
    py::dict d = Base(name, "integer", doc, "");
    d["default"] = *value;
    d["min"] = min;
    d["max"] = max;
    params.append(d);
  }
  void Flag(const char* name, bool* value, const char* doc) override {
    py::dict d = Base(name, "bool", doc, "");
    d["default"] = *value;
    params.append(d);
  }
  void Choice(const char* name, std::string* value, const char* doc,
              std::initializer_list<const char*> choices) override {
    py::dict d = Base(name, "choice", doc, "");
    d["default"] = *value;
    py::list list;
    for (const char* c : choices) list.append(c);
    d["choices"] = list;
    params.append(d);
  }
  void Text(const char* name, std::string* value, const char* doc) override {
    py::dict d = Base(name, "string", doc, "");
    d["default"] = *value;
    params.append(d);
  }
  void RealList(const char* name, std::vector<double>* value, const char* doc, const char* unit,
                const RealBounds& each) override {
    py::dict d = Base(name, "real list", doc, unit);
    d["default"] = *value;
    d["min"] = each.min;
    d["max"] = each.max;
    d["min_open"] = each.min_open;
    d["max_open"] = each.max_open;
    params.append(d);
  }
  void StringList(const char* name, std::vector<std::string>* value, const char* doc) override {
    py::dict d = Base(name, "string list", doc, "");
    d["default"] = *value;
    params.append(d);
  }
  py::list params;

 private:
  static py::dict Base(const char* name, const char* type, const char* doc, const char* unit) {
    py::dict d;
    d["name"] = name;
    d["type"] = type;
    d["doc"] = doc;
    d["unit"] = unit;
    return d;
  }
};

/// The parameters of a catalogue entry from a default instance, or from its text docs when the
/// entry cannot be instantiated (an unavailable method).
template <class Entry, class Make>
py::list DescribeEntry(const Entry& entry, Make make) {
  try {
    auto instance = make();
    ParamRecorder recorder;
    instance->VisitParams(recorder);
    return recorder.params;
  } catch (const InputError&) {
    py::list params;
    for (const ParamDoc& doc : entry.describe()) {
      py::dict d;
      d["name"] = doc.name;
      d["type"] = doc.type;
      d["doc"] = doc.doc;
      d["unit"] = doc.unit;
      d["default"] = doc.default_value;
      d["range"] = doc.range;
      params.append(d);
    }
    return params;
  }
}

/// `wrenchbench.methods()`: every catalogue entry.
py::list Methods() {
  py::list out;
  for (const MethodEntry& e : BuiltinMethods()) {
    py::dict d;
    d["id"] = e.info.id;
    d["name"] = e.info.display_name;
    d["reference"] = e.info.citation;
    d["summary"] = e.info.summary;
    d["invariance_note"] = e.info.invariance_note;
    d["auxiliary"] = e.info.auxiliary;
    d["available"] = e.available;
    d["unavailable_reason"] = e.unavailable_reason;
    const Capabilities& c = e.info.capabilities;
    py::dict caps;
    caps["needs_inertias"] = c.needs_inertias;
    caps["needs_commanded_acceleration"] = c.needs_commanded_acceleration;
    caps["needs_twist"] = c.needs_twist;
    caps["iterative"] = c.iterative;
    caps["allocation_free"] = c.allocation_free;
    caps["rotation_invariant"] = c.rotation_invariant;
    caps["permutation_invariant"] = c.permutation_invariant;
    caps["time_series"] = c.time_series;
    caps["min_effectors"] = c.min_effectors;
    caps["max_effectors"] =
        c.max_effectors == INT_MAX ? py::object(py::none()) : py::object(py::int_(c.max_effectors));
    d["capabilities"] = caps;
    d["params"] = e.available ? DescribeEntry(e, [&e] { return e.create({}, {}); })
                              : DescribeEntry(e, []() -> std::unique_ptr<Method> {
                                  throw InputError("unavailable");
                                });
    out.append(d);
  }
  return out;
}

/// `wrenchbench.scenes()`: every scene catalogue entry.
py::list Scenes() {
  py::list out;
  for (const SceneEntry& e : BuiltinScenes()) {
    py::dict d;
    d["id"] = e.info.id;
    d["name"] = e.info.display_name;
    d["reference"] = e.info.citation;
    d["summary"] = e.info.summary;
    d["truth"] = e.info.truth;
    d["reference_decomposition"] = e.info.reference;
    d["scenarios"] = e.info.scenarios;
    d["time_series"] = e.info.time_series;
    d["params"] = DescribeEntry(e, [&e] { return e.create({}, {}); });
    out.append(d);
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Arrays

/// A read-only numpy view of `rows` × `cols` doubles at `data` (C order), kept alive by `owner`.
py::array View(const double* data, py::ssize_t rows, py::ssize_t cols, const py::object& owner) {
  py::array a(
      py::dtype::of<double>(), {rows, cols},
      {static_cast<py::ssize_t>(cols * sizeof(double)), static_cast<py::ssize_t>(sizeof(double))},
      data, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// A read-only 1-D numpy view of `size` doubles at `data`, kept alive by `owner`.
py::array View1(const double* data, py::ssize_t size, const py::object& owner) {
  py::array a(py::dtype::of<double>(), {size}, {static_cast<py::ssize_t>(sizeof(double))}, data,
              owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

/// Hands `values` to numpy without copying: the array owns the vector through a capsule.
template <class T>
py::array Owned(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* heap = new std::vector<T>(std::move(values));
  py::capsule owner(heap, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, heap->data(), owner);
}

/// Checks that `a` has `ndim` dimensions with the given trailing sizes (-1: any) and returns
/// its leading sizes; throws InputError naming `what` otherwise.
std::vector<py::ssize_t> CheckShape(const RealArray& a, const char* what,
                                    std::initializer_list<py::ssize_t> trailing,
                                    std::initializer_list<int> ndims) {
  bool ok = false;
  for (int nd : ndims) ok = ok || a.ndim() == nd;
  std::string expect;
  for (py::ssize_t t : trailing) expect += (t < 0 ? std::string("n") : std::to_string(t)) + " x ";
  if (!expect.empty()) expect.resize(expect.size() - 3);
  if (ok) {
    const auto lead =
        static_cast<py::ssize_t>(a.ndim()) - static_cast<py::ssize_t>(trailing.size());
    py::ssize_t k = lead;
    for (py::ssize_t t : trailing) {
      if (t >= 0 && a.shape(k) != t) ok = false;
      ++k;
    }
    if (ok) return std::vector<py::ssize_t>(a.shape(), a.shape() + a.ndim());
  }
  std::string got;
  for (py::ssize_t k = 0; k < a.ndim(); ++k) got += std::to_string(a.shape(k)) + " x ";
  if (!got.empty()) got.resize(got.size() - 3);
  throw InputError("expected an array of shape (" + expect + ")" +
                       (ndims.size() > 1 ? " or one such per sample" : "") + ", got (" + got + ")",
                   what);
}

/// Optional per-problem inputs as given from Python (None = absent).
struct Extras {
  std::optional<RealArray> mass, rotational_inertia, commanded_acceleration, linear_velocity,
      angular_velocity;
};

/// Reads the extras' keyword arguments.
Extras ReadExtras(const py::object& mass, const py::object& rotational_inertia,
                  const py::object& commanded_acceleration, const py::object& linear_velocity,
                  const py::object& angular_velocity) {
  auto real_array = [](const py::object& value, const char* what) {
    RealArray a = RealArray::ensure(value);
    if (!a) throw InputError("expected an array of real numbers", what);
    return a;
  };
  Extras e;
  if (!mass.is_none()) e.mass = real_array(mass, "mass");
  if (!rotational_inertia.is_none())
    e.rotational_inertia = real_array(rotational_inertia, "rotational_inertia");
  if (!commanded_acceleration.is_none())
    e.commanded_acceleration = real_array(commanded_acceleration, "commanded_acceleration");
  if (!linear_velocity.is_none())
    e.linear_velocity = real_array(linear_velocity, "linear_velocity");
  if (!angular_velocity.is_none())
    e.angular_velocity = real_array(angular_velocity, "angular_velocity");
  return e;
}

/// Raw pointers to one series' inputs with per-sample strides (0: the same for every sample),
/// so samples are filled into a Problem without the GIL.
struct SeriesInputs {
  py::ssize_t samples = 1;
  py::ssize_t n = 0;
  const double* r = nullptr;
  py::ssize_t r_stride = 0;
  const double* h = nullptr;
  py::ssize_t h_stride = 0;
  const double* mass = nullptr;
  py::ssize_t mass_stride = 0;
  const double* inertia = nullptr;
  py::ssize_t inertia_stride = 0;
  const double* acceleration = nullptr;
  py::ssize_t acceleration_stride = 0;
  const double* linear_velocity = nullptr;
  py::ssize_t linear_velocity_stride = 0;
  const double* angular_velocity = nullptr;
  py::ssize_t angular_velocity_stride = 0;

  /// Copies sample `t` into `p` (sized for n effectors beforehand).
  void Fill(py::ssize_t t, Problem* p) const {
    const Eigen::Index ne = n;
    p->r = Eigen::Map<const Positions>(r + t * r_stride, 3, ne);
    p->h = Eigen::Map<const Wrenches>(h + t * h_stride, 6, ne);
    if (mass != nullptr) p->mass = Eigen::Map<const Eigen::VectorXd>(mass + t * mass_stride, ne);
    if (inertia != nullptr) {
      // numpy (n, 3, 3) row-major: J_i(a, b) at 9 i + 3 a + b; Eigen 3 x 3n: J_i(a, b) at (a, 3i +
      // b).
      const double* j = inertia + t * inertia_stride;
      for (Eigen::Index i = 0; i < ne; ++i)
        for (Eigen::Index a = 0; a < 3; ++a)
          for (Eigen::Index b = 0; b < 3; ++b)
            p->rotational_inertia(a, 3 * i + b) = j[9 * i + 3 * a + b];
    }
    if (acceleration != nullptr)
      p->commanded_acceleration =
          Eigen::Map<const Wrenches>(acceleration + t * acceleration_stride, 6, ne);
    if (linear_velocity != nullptr)
      p->linear_velocity = Eigen::Map<const Vector3d>(linear_velocity + t * linear_velocity_stride);
    if (angular_velocity != nullptr)
      p->angular_velocity =
          Eigen::Map<const Vector3d>(angular_velocity + t * angular_velocity_stride);
  }

  /// Sizes `p`'s fields for n effectors (the ones present).
  void Size(Problem* p) const {
    p->Resize(n);
    p->mass.resize(mass != nullptr ? n : 0);
    p->rotational_inertia.resize(3, inertia != nullptr ? 3 * n : 0);
    p->commanded_acceleration.resize(6, acceleration != nullptr ? n : 0);
    p->has_twist = linear_velocity != nullptr || angular_velocity != nullptr;
    p->linear_velocity.setZero();
    p->angular_velocity.setZero();
  }
};

/// Validates r, h and the extras for one problem (`series` false: r n × 3, h n × 6) or a
/// series (h T × n × 6, r and every extra either per sample or shared by all samples).
SeriesInputs ReadInputs(const RealArray& r, const RealArray& h, const Extras& e, bool series) {
  SeriesInputs in;
  const auto hs = series ? CheckShape(h, "h", {-1, 6}, {3}) : CheckShape(h, "h", {-1, 6}, {2});
  in.samples = series ? hs[0] : 1;
  in.n = hs[hs.size() - 2];
  if (in.n < 1) throw InputError("needs at least one effector (a row of h)", "h");
  in.h = h.data();
  in.h_stride = 6 * in.n;
  // One helper per input: shape (…) or (T, …); the trailing shape must match n.
  auto bind = [&](const RealArray& a, const char* what, std::initializer_list<py::ssize_t> tail,
                  py::ssize_t per_sample, const double** data, py::ssize_t* stride) {
    const int base = static_cast<int>(tail.size());
    const auto s =
        series ? CheckShape(a, what, tail, {base, base + 1}) : CheckShape(a, what, tail, {base});
    const bool has_lead = static_cast<int>(s.size()) == base + 1;
    if (has_lead && s[0] != in.samples) {
      throw InputError(
          "has " + std::to_string(s[0]) + " samples, h has " + std::to_string(in.samples), what);
    }
    py::ssize_t size = 1;
    for (std::size_t k = has_lead ? 1 : 0; k < s.size(); ++k) size *= s[k];
    if (size != per_sample) {
      throw InputError("does not match the " + std::to_string(in.n) + " effectors of h", what);
    }
    *data = a.data();
    *stride = has_lead ? per_sample : 0;
  };
  bind(r, "r", {-1, 3}, 3 * in.n, &in.r, &in.r_stride);
  if (e.mass) bind(*e.mass, "mass", {-1}, in.n, &in.mass, &in.mass_stride);
  if (e.rotational_inertia)
    bind(*e.rotational_inertia, "rotational_inertia", {-1, 3, 3}, 9 * in.n, &in.inertia,
         &in.inertia_stride);
  if (e.commanded_acceleration)
    bind(*e.commanded_acceleration, "commanded_acceleration", {-1, 6}, 6 * in.n, &in.acceleration,
         &in.acceleration_stride);
  if (e.linear_velocity)
    bind(*e.linear_velocity, "linear_velocity", {3}, 3, &in.linear_velocity,
         &in.linear_velocity_stride);
  if (e.angular_velocity)
    bind(*e.angular_velocity, "angular_velocity", {3}, 3, &in.angular_velocity,
         &in.angular_velocity_stride);
  return in;
}

/// Measure settings from the cost weights, checked as `bench decompose --cost-s/--cost-w`.
MeasureSettings Settings(int cost_s, double cost_w) {
  if (cost_s != 0 && cost_s != 1) throw InputError("must be 0 or 1", "cost_s");
  if (!(cost_w >= 0.0 && cost_w < 1.0)) throw InputError("must be in [0, 1)", "cost_w");
  MeasureSettings settings;
  settings.cost.s = cost_s;
  settings.cost.w = cost_w;
  return settings;
}

// ---------------------------------------------------------------------------------------------
// Results

/// `wrenchbench.Measures`: the per-sample measures of Donner2018 Sec. IV.
struct PyMeasures {
  SampleMeasures m;
  bool valid = false;  ///< false when the decomposition was not ok (every value NaN)
};

/// `wrenchbench.Result`: one decomposition with its measures.
struct PyResult {
  Decomposition d;
  std::shared_ptr<PyMeasures> measures = std::make_shared<PyMeasures>();
  std::string method;
  long long solve_ns = 0;
};

double Measured(const PyMeasures& m, double value) { return m.valid ? value : kNaN; }

// ---------------------------------------------------------------------------------------------
// Methods

/// `wrenchbench.Method`: one configured method instance (keeps warm-start state).
class PyMethod {
 public:
  PyMethod(const std::string& id, const py::dict& params)
      : method_(CreateMethod(BuiltinMethods(), id, ToParamValues(params))) {}

  const Method& method() const { return *method_; }
  std::map<std::string, std::string> EffectiveParams() { return method_->EffectiveParams(); }

  void SetWarmStart(bool enabled) {
    py::gil_scoped_release release;  // a series may hold the mutex for a while
    std::lock_guard<std::mutex> lock(mutex_);
    method_->SetWarmStart(enabled);
    warm_start_ = enabled;
  }
  bool warm_start() const { return warm_start_; }

  /// Decomposes one problem; the GIL is released during the solve and the measures.
  std::shared_ptr<PyResult> Decompose(const RealArray& r, const RealArray& h, const Extras& extras,
                                      int cost_s, double cost_w) {
    const MeasureSettings settings = Settings(cost_s, cost_w);
    const SeriesInputs in = ReadInputs(r, h, extras, false);
    auto result = std::make_shared<PyResult>();
    result->method = method_->info().id;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      in.Size(&problem_);
      in.Fill(0, &problem_);
      result->d.Resize(in.n);
      result->measures->m.Resize(in.n);
      const auto start = std::chrono::steady_clock::now();
      method_->Decompose(problem_, &result->d);
      const auto stop = std::chrono::steady_clock::now();
      result->solve_ns = std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count();
      if (result->d.status == Status::kOk) {
        ComputeMeasures(problem_, result->d, settings, &result->measures->m);
        result->measures->valid = true;
      }
    }
    return result;
  }

  /// Decomposes a series sample by sample (warm-started when enabled) into per-sample arrays.
  py::dict DecomposeSeries(const RealArray& r, const RealArray& h, const Extras& extras, int cost_s,
                           double cost_w) {
    const MeasureSettings settings = Settings(cost_s, cost_w);
    const SeriesInputs in = ReadInputs(r, h, extras, true);
    const auto count = static_cast<std::size_t>(in.samples);
    const auto n = static_cast<std::size_t>(in.n);
    std::vector<double> h_M(count * 6 * n, kNaN), h_I(count * 6 * n, kNaN);
    std::vector<double> F_I(count, kNaN), T_I(count, kNaN), F_I_ns(count, kNaN),
        T_I_ns(count, kNaN), gamma(count, kNaN), cost(count, kNaN), violation(count, kNaN);
    std::vector<std::int64_t> iterations(count, 0), solve_ns(count, 0);
    std::vector<std::int8_t> status(count, 0);
    // Filled while the GIL is released: the buffer is taken before, and only written then.
    py::array_t<bool> warm_started(static_cast<py::ssize_t>(count));
    bool* warm = warm_started.mutable_data();
    std::vector<std::pair<std::size_t, std::string>> messages;
    {
      py::gil_scoped_release release;
      std::lock_guard<std::mutex> lock(mutex_);
      in.Size(&problem_);
      Decomposition d;
      d.Resize(in.n);
      SampleMeasures m;
      m.Resize(in.n);
      for (std::size_t t = 0; t < count; ++t) {
        in.Fill(static_cast<py::ssize_t>(t), &problem_);
        const auto start = std::chrono::steady_clock::now();
        method_->Decompose(problem_, &d);
        const auto stop = std::chrono::steady_clock::now();
        solve_ns[t] = std::chrono::duration_cast<std::chrono::nanoseconds>(stop - start).count();
        iterations[t] = d.iterations;
        warm[t] = d.warm_started;
        status[t] = static_cast<std::int8_t>(d.status);
        if (!d.message.empty()) messages.emplace_back(t, d.message);
        if (d.status != Status::kOk) continue;
        ComputeMeasures(problem_, d, settings, &m);
        std::copy(d.h_M.data(), d.h_M.data() + 6 * n, h_M.begin() + static_cast<long>(t * 6 * n));
        std::copy(d.h_I.data(), d.h_I.data() + 6 * n, h_I.begin() + static_cast<long>(t * 6 * n));
        F_I[t] = m.F_I;
        T_I[t] = m.T_I;
        F_I_ns[t] = m.F_I_nullspace;
        T_I_ns[t] = m.T_I_nullspace;
        gamma[t] = m.gamma;
        cost[t] = m.cost_manipulation;
        violation[t] = m.plausibility_violation;
      }
    }
    const auto T = static_cast<py::ssize_t>(count);
    const auto N = static_cast<py::ssize_t>(n);
    py::dict out;
    out["method"] = method_->info().id;
    out["h_M"] = Owned(std::move(h_M), {T, N, 6});
    out["h_I"] = Owned(std::move(h_I), {T, N, 6});
    out["F_I"] = Owned(std::move(F_I), {T});
    out["T_I"] = Owned(std::move(T_I), {T});
    out["F_I_nullspace"] = Owned(std::move(F_I_ns), {T});
    out["T_I_nullspace"] = Owned(std::move(T_I_ns), {T});
    out["gamma"] = Owned(std::move(gamma), {T});
    out["cost"] = Owned(std::move(cost), {T});
    out["plausibility_violation"] = Owned(std::move(violation), {T});
    out["iterations"] = Owned(std::move(iterations), {T});
    out["warm_started"] = warm_started;
    out["solve_ns"] = Owned(std::move(solve_ns), {T});
    out["status_code"] = Owned(std::move(status), {T});
    py::dict message_dict;
    for (auto& [t, text] : messages) message_dict[py::int_(t)] = text;
    out["messages"] = message_dict;
    return out;
  }

 private:
  std::unique_ptr<Method> method_;
  std::mutex mutex_;
  Problem problem_;
  bool warm_start_ = false;
};

/// `wrenchbench.measures(r, h, h_M)`: the measures of h_M as a decomposition of h.
std::shared_ptr<PyMeasures> ComputeMeasuresOf(const RealArray& r, const RealArray& h,
                                              const RealArray& h_M, const Extras& extras,
                                              int cost_s, double cost_w) {
  const MeasureSettings settings = Settings(cost_s, cost_w);
  const SeriesInputs in = ReadInputs(r, h, extras, false);
  CheckShape(h_M, "h_M", {in.n, 6}, {2});
  auto out = std::make_shared<PyMeasures>();
  {
    py::gil_scoped_release release;
    Problem p;
    in.Size(&p);
    in.Fill(0, &p);
    Decomposition d;
    d.Resize(in.n);
    d.h_M = Eigen::Map<const Wrenches>(h_M.data(), 6, in.n);
    d.h_I = p.h - d.h_M;
    out->m.Resize(in.n);
    ComputeMeasures(p, d, settings, &out->m);
    out->valid = true;
  }
  return out;
}

// ---------------------------------------------------------------------------------------------
// Scenes

/// `wrenchbench.run_scene(id, seed, **params)`: records a scene into per-sample arrays.
py::dict RunScene(const std::string& id, std::uint64_t seed, const py::dict& params) {
  const SceneEntry* entry = FindScene(BuiltinScenes(), id);
  if (entry == nullptr) {
    std::vector<std::string> known;
    for (const auto& e : BuiltinScenes()) known.push_back(e.info.id);
    throw InputError("unknown scene '" + id + "'", "scene", UnknownNameHint(id, known));
  }
  std::unique_ptr<Scene> scene = entry->create(ToParamValues(params), {});
  std::vector<double> time, r, h, mass, inertia, acceleration, v_lin, v_ang, F_truth, T_truth,
      h_truth, F_ref, T_ref, h_ref, position, heading;
  Eigen::Index n = -1;
  bool has_inertias = false, has_acceleration = false, has_twist = false;
  std::string error;
  {
    py::gil_scoped_release release;
    auto append = [](std::vector<double>* v, const double* data, Eigen::Index size) {
      v->insert(v->end(), data, data + size);
    };
    scene->Record(seed, [&](const Sample& s) {
      const Problem& p = s.problem;
      if (n < 0) {
        n = p.n();
        has_inertias = p.has_inertias();
        has_acceleration = p.has_commanded_acceleration();
        has_twist = p.has_twist;
      } else if (p.n() != n || p.has_inertias() != has_inertias ||
                 p.has_commanded_acceleration() != has_acceleration || p.has_twist != has_twist) {
        error = "sample " + std::to_string(time.size()) +
                " changes the number of effectors or the inputs present; run_scene needs the "
                "same for every sample (for the random scene set effectors_min = effectors_max)";
        return false;
      }
      time.push_back(s.time_s);
      append(&r, p.r.data(), 3 * n);
      append(&h, p.h.data(), 6 * n);
      if (has_inertias) {
        append(&mass, p.mass.data(), n);
        for (Eigen::Index i = 0; i < n; ++i)  // back to numpy's (n, 3, 3) row-major order
          for (Eigen::Index a = 0; a < 3; ++a)
            for (Eigen::Index b = 0; b < 3; ++b)
              inertia.push_back(p.rotational_inertia(a, 3 * i + b));
      }
      if (has_acceleration) append(&acceleration, p.commanded_acceleration.data(), 6 * n);
      if (has_twist) {
        append(&v_lin, p.linear_velocity.data(), 3);
        append(&v_ang, p.angular_velocity.data(), 3);
      }
      F_truth.push_back(s.F_I_truth);
      T_truth.push_back(s.T_I_truth);
      F_ref.push_back(s.F_I_reference);
      T_ref.push_back(s.T_I_reference);
      if (s.h_I_truth.cols() == n) {
        append(&h_truth, s.h_I_truth.data(), 6 * n);
      } else {
        h_truth.insert(h_truth.end(), static_cast<std::size_t>(6 * n), kNaN);
      }
      if (s.h_I_reference.cols() == n) {
        append(&h_ref, s.h_I_reference.data(), 6 * n);
      } else {
        h_ref.insert(h_ref.end(), static_cast<std::size_t>(6 * n), kNaN);
      }
      append(&position, s.object_position.data(), 3);
      heading.push_back(s.object_heading_rad);
      return true;
    });
  }
  if (!error.empty()) throw InputError(error, "scene");
  const auto T = static_cast<py::ssize_t>(time.size());
  const auto N = static_cast<py::ssize_t>(n < 0 ? 0 : n);
  py::dict out;
  out["scene"] = id;
  out["scenario"] = scene->scenario();
  out["seed"] = seed;
  out["time_series"] = entry->info.time_series;
  out["params"] = scene->EffectiveParams();
  out["time_s"] = Owned(std::move(time), {T});
  out["r"] = Owned(std::move(r), {T, N, 3});
  out["h"] = Owned(std::move(h), {T, N, 6});
  if (has_inertias) {
    out["mass"] = Owned(std::move(mass), {T, N});
    out["rotational_inertia"] = Owned(std::move(inertia), {T, N, 3, 3});
  }
  if (has_acceleration) out["commanded_acceleration"] = Owned(std::move(acceleration), {T, N, 6});
  if (has_twist) {
    out["linear_velocity"] = Owned(std::move(v_lin), {T, 3});
    out["angular_velocity"] = Owned(std::move(v_ang), {T, 3});
  }
  out["F_I_truth"] = Owned(std::move(F_truth), {T});
  out["T_I_truth"] = Owned(std::move(T_truth), {T});
  out["h_I_truth"] = Owned(std::move(h_truth), {T, N, 6});
  out["F_I_reference"] = Owned(std::move(F_ref), {T});
  out["T_I_reference"] = Owned(std::move(T_ref), {T});
  out["h_I_reference"] = Owned(std::move(h_ref), {T, N, 6});
  out["object_position"] = Owned(std::move(position), {T, 3});
  out["object_heading"] = Owned(std::move(heading), {T});
  return out;
}

// ---------------------------------------------------------------------------------------------
// Results database

/// `_core.query(path, sql)`: a read-only query as (column names, one list per column), NULL as
/// None. The rows are read without the GIL.
py::tuple Query(const std::string& path, const std::string& sql) {
  std::vector<std::string> columns;
  std::vector<std::vector<DbValue>> data;
  {
    py::gil_scoped_release release;
    ResultsDb db(path, ResultsDb::Mode::kReadOnly);
    db.Query(sql, [&](const std::vector<std::string>& names, const std::vector<DbValue>& row) {
      if (columns.empty()) {
        columns = names;
        data.resize(names.size());
      }
      for (std::size_t k = 0; k < row.size() && k < data.size(); ++k) data[k].push_back(row[k]);
    });
  }
  py::list cols;
  for (const auto& column : data) {
    py::list values;
    for (const DbValue& v : column) {
      if (const auto* i = std::get_if<long long>(&v)) {
        values.append(*i);
      } else if (const auto* d = std::get_if<double>(&v)) {
        values.append(*d);
      } else if (const auto* s = std::get_if<std::string>(&v)) {
        values.append(*s);
      } else {
        values.append(py::none());
      }
    }
    cols.append(values);
  }
  return py::make_tuple(columns, cols);
}

}  // namespace

/// Defines the module's classes and functions.
void Define(py::module_& m) {
  m.doc() = "WrenchBench: wrench decomposition methods, measures and scenes (compiled core)";
  m.attr("__version__") = WB_VERSION;
  py::register_exception<InputError>(m, "InputError", PyExc_ValueError);

  m.def("methods", &Methods, "Every method of the catalogue with its parameters and reference.");
  m.def("scenes", &Scenes, "Every scene of the catalogue with its parameters and reference.");

  py::class_<PyMeasures, std::shared_ptr<PyMeasures>>(
      m, "Measures",
      "Per-sample measures of Donner2018 Sec. IV (NaN when the decomposition failed)")
      .def_property_readonly(
          "F_I", [](const PyMeasures& s) { return Measured(s, s.m.F_I); },
          "F_I = 1/2 sum ||f_I,i|| [N] (Donner2018 eq. 28)")
      .def_property_readonly(
          "T_I", [](const PyMeasures& s) { return Measured(s, s.m.T_I); },
          "T_I = 1/2 sum ||t_o,I,i|| [N m] (Donner2018 eq. 28)")
      .def_property_readonly(
          "F_I_nullspace", [](const PyMeasures& s) { return Measured(s, s.m.F_I_nullspace); },
          "eq. 28 of h - h_M (= F_I unless the method reports its own) [N]")
      .def_property_readonly(
          "T_I_nullspace", [](const PyMeasures& s) { return Measured(s, s.m.T_I_nullspace); },
          "eq. 28 of h - h_M (= T_I unless the method reports its own) [N m]")
      .def_property_readonly(
          "cost", [](const PyMeasures& s) { return Measured(s, s.m.cost_manipulation); },
          "J(h_M) (Donner2018 eq. 17)")
      .def_property_readonly(
          "cost_applied", [](const PyMeasures& s) { return Measured(s, s.m.cost_applied); },
          "J(h) (Donner2018 eq. 17)")
      .def_property_readonly(
          "gamma", [](const PyMeasures& s) { return Measured(s, s.m.gamma); },
          "gamma = 1 - J(h_M)/J(h) (Donner2018 eq. 29)")
      .def_property_readonly(
          "plausibility_violation",
          [](const PyMeasures& s) { return Measured(s, s.m.plausibility_violation); },
          "largest distance of h_M outside the balls (19)-(21) [N or N m]")
      .def_property_readonly(
          "energy_flow_internal",
          [](const PyMeasures& s) { return Measured(s, s.m.energy_flow_internal); },
          "internal energy flow E_I [W] (NaN without the object twist)")
      .def_property_readonly(
          "alpha_f",
          [](py::object self) {
            auto& s = py::cast<PyMeasures&>(self);
            return View1(s.m.alpha_f.data(), s.m.alpha_f.size(), self);
          },
          "force load shares alpha_f,i (Donner2018 eq. 25), a view")
      .def_property_readonly(
          "alpha_t",
          [](py::object self) {
            auto& s = py::cast<PyMeasures&>(self);
            return View1(s.m.alpha_t.data(), s.m.alpha_t.size(), self);
          },
          "torque load shares alpha_t,i (Donner2018 eq. 25), a view")
      .def_property_readonly(
          "beta",
          [](py::object self) {
            auto& s = py::cast<PyMeasures&>(self);
            return View1(s.m.beta.data(), s.m.beta.size(), self);
          },
          "energy shares beta_i (Donner2018 eq. 26), a view")
      .def_property_readonly(
          "beta_lin",
          [](py::object self) {
            auto& s = py::cast<PyMeasures&>(self);
            return View1(s.m.beta_lin.data(), s.m.beta_lin.size(), self);
          },
          "translational energy shares (Donner2018 eq. 27), a view")
      .def_property_readonly(
          "beta_rot",
          [](py::object self) {
            auto& s = py::cast<PyMeasures&>(self);
            return View1(s.m.beta_rot.data(), s.m.beta_rot.size(), self);
          },
          "rotational energy shares (Donner2018 eq. 27), a view");

  py::class_<PyResult, std::shared_ptr<PyResult>>(
      m, "Result", "One decomposition h = h_M + h_I (Donner2018 eq. 5)")
      .def_readonly("method", &PyResult::method, "method id")
      .def_property_readonly(
          "status", [](const PyResult& r) { return std::string(StatusName(r.d.status)); },
          "'ok', 'not_applicable' or 'failed'")
      .def_property_readonly("ok", [](const PyResult& r) { return r.d.status == Status::kOk; })
      .def_property_readonly(
          "message", [](const PyResult& r) { return r.d.message; },
          "why, when the status is not ok (or a note)")
      .def_property_readonly(
          "h_M",
          [](py::object self) {
            auto& r = py::cast<PyResult&>(self);
            return View(r.d.h_M.data(), r.d.h_M.cols(), 6, self);
          },
          "manipulation wrench, n x 6 [f; t] per effector: a read-only view (no copy)")
      .def_property_readonly(
          "h_I",
          [](py::object self) {
            auto& r = py::cast<PyResult&>(self);
            return View(r.d.h_I.data(), r.d.h_I.cols(), 6, self);
          },
          "internal wrench h - h_M, n x 6: a read-only view (no copy)")
      .def_property_readonly("measures", [](const PyResult& r) { return r.measures; })
      .def_property_readonly(
          "F_I", [](const PyResult& r) { return Measured(*r.measures, r.measures->m.F_I); },
          "[N], Donner2018 eq. 28 (the method's own where it defines one)")
      .def_property_readonly(
          "T_I", [](const PyResult& r) { return Measured(*r.measures, r.measures->m.T_I); },
          "[N m], Donner2018 eq. 28 (the method's own where it defines one)")
      .def_property_readonly(
          "gamma", [](const PyResult& r) { return Measured(*r.measures, r.measures->m.gamma); },
          "Donner2018 eq. 29")
      .def_property_readonly(
          "cost",
          [](const PyResult& r) { return Measured(*r.measures, r.measures->m.cost_manipulation); },
          "J(h_M), Donner2018 eq. 17")
      .def_property_readonly("iterations", [](const PyResult& r) { return r.d.iterations; })
      .def_property_readonly(
          "certificate",
          [](const PyResult& r) {
            py::dict c;
            c["iterations"] = r.d.iterations;
            c["primal_residual"] = r.d.primal_residual;
            c["dual_residual"] = r.d.dual_residual;
            c["duality_gap"] = r.d.duality_gap;
            c["backend"] = std::string(r.d.backend);
            c["fallback"] = r.d.fallback;
            c["warm_started"] = r.d.warm_started;
            return c;
          },
          "solver iterations, residuals and duality gap (zero for closed-form methods)")
      .def_property_readonly(
          "auxiliary",
          [](py::object self) {
            auto& r = py::cast<PyResult&>(self);
            return View1(r.d.auxiliary.data(), r.d.auxiliary.size(), self);
          },
          "method-specific outputs (see the catalogue's 'auxiliary'), a view")
      .def_readonly("solve_ns", &PyResult::solve_ns, "wall time of the solve [ns]")
      .def("__repr__", [](const PyResult& r) {
        std::string s = "<wrenchbench.Result " + r.method + " " + StatusName(r.d.status);
        if (r.measures->valid) {
          s += " F_I=" + py::cast<std::string>(py::repr(py::float_(r.measures->m.F_I))) +
               " T_I=" + py::cast<std::string>(py::repr(py::float_(r.measures->m.T_I))) +
               " gamma=" + py::cast<std::string>(py::repr(py::float_(r.measures->m.gamma)));
        } else {
          s += ": " + r.d.message;
        }
        return s + ">";
      });

  py::class_<PyMethod>(m, "Method", "A configured method instance (keeps warm-start state)")
      .def(py::init([](const std::string& id, const py::kwargs& params) {
             return std::make_unique<PyMethod>(id, params);
           }),
           py::arg("id"))
      .def_property_readonly("id", [](const PyMethod& p) { return p.method().info().id; })
      .def_property_readonly("reference",
                             [](const PyMethod& p) { return p.method().info().citation; })
      .def_property_readonly("params", &PyMethod::EffectiveParams, "effective parameters")
      .def_property("warm_start", &PyMethod::warm_start, &PyMethod::SetWarmStart,
                    "start each solve from the previous one (iterative methods)")
      .def(
          "decompose",
          [](PyMethod& self, const RealArray& r, const RealArray& h, const py::object& mass,
             const py::object& rotational_inertia, const py::object& commanded_acceleration,
             const py::object& linear_velocity, const py::object& angular_velocity, int cost_s,
             double cost_w) {
            return self.Decompose(r, h,
                                  ReadExtras(mass, rotational_inertia, commanded_acceleration,
                                             linear_velocity, angular_velocity),
                                  cost_s, cost_w);
          },
          py::arg("r"), py::arg("h"), py::kw_only(), py::arg("mass") = py::none(),
          py::arg("rotational_inertia") = py::none(),
          py::arg("commanded_acceleration") = py::none(), py::arg("linear_velocity") = py::none(),
          py::arg("angular_velocity") = py::none(), py::arg("cost_s") = 0, py::arg("cost_w") = 0.5)
      .def(
          "decompose_series",
          [](PyMethod& self, const RealArray& r, const RealArray& h, const py::object& mass,
             const py::object& rotational_inertia, const py::object& commanded_acceleration,
             const py::object& linear_velocity, const py::object& angular_velocity, int cost_s,
             double cost_w) {
            return self.DecomposeSeries(r, h,
                                        ReadExtras(mass, rotational_inertia, commanded_acceleration,
                                                   linear_velocity, angular_velocity),
                                        cost_s, cost_w);
          },
          py::arg("r"), py::arg("h"), py::kw_only(), py::arg("mass") = py::none(),
          py::arg("rotational_inertia") = py::none(),
          py::arg("commanded_acceleration") = py::none(), py::arg("linear_velocity") = py::none(),
          py::arg("angular_velocity") = py::none(), py::arg("cost_s") = 0, py::arg("cost_w") = 0.5);

  m.def(
      "measures",
      [](const RealArray& r, const RealArray& h, const RealArray& h_M,
         const py::object& linear_velocity, const py::object& angular_velocity, int cost_s,
         double cost_w) {
        return ComputeMeasuresOf(
            r, h, h_M,
            ReadExtras(py::none(), py::none(), py::none(), linear_velocity, angular_velocity),
            cost_s, cost_w);
      },
      py::arg("r"), py::arg("h"), py::arg("h_M"), py::kw_only(),
      py::arg("linear_velocity") = py::none(), py::arg("angular_velocity") = py::none(),
      py::arg("cost_s") = 0, py::arg("cost_w") = 0.5,
      "The measures of Donner2018 Sec. IV for h_M as the manipulation part of h.");
  m.def(
      "run_scene",
      [](const std::string& id, std::uint64_t seed, const py::kwargs& params) {
        return RunScene(id, seed, params);
      },
      py::arg("id"), py::arg("seed") = 1, "Records a scene into per-sample numpy arrays.");
  m.def("query", &Query, py::arg("path"), py::arg("sql"),
        "A read-only SQL query of a results database: (columns, one list per column).");
}

}  // namespace wb::python

PYBIND11_MODULE(_core, m) { wb::python::Define(m); }
