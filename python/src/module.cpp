// shaketraj._core: the runs of runs.hpp for the Python package (python/shaketraj/,
// docs/python.md). The GIL is released while a run computes; its progress lines go to a
// Python callable and, on the main thread, check for signals, so Ctrl-C stops a run at its
// next line and raises KeyboardInterrupt.
#include <Python.h>
#include <nanobind/nanobind.h>
#include <nanobind/ndarray.h>
#include <nanobind/stl/complex.h>
#include <nanobind/stl/optional.h>
#include <nanobind/stl/string.h>
#include <nanobind/stl/vector.h>
#include <yaml-cpp/yaml.h>

#include <exception>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "runs.hpp"
#include "shaketraj/io/errors.hpp"
#include "shaketraj/signal/response_spectrum.hpp"

namespace nb = nanobind;
using namespace nb::literals;

namespace shaketraj::python {

namespace {

/// Text from the library as a Python str; bytes that are not UTF-8 (a file name, a value
/// echoed from a file) become U+FFFD instead of an error.
nb::str text(const std::string& s) {
  PyObject* o = PyUnicode_DecodeUTF8(s.data(), static_cast<Py_ssize_t>(s.size()), "replace");
  if (!o) throw nb::python_error();
  return nb::steal<nb::str>(o);
}

using Array = nb::ndarray<nb::numpy, double, nb::ndim<1>>;

/// A numpy array that owns `v`.
Array array(std::vector<double> v) {
  auto* owned = new std::vector<double>(std::move(v));
  nb::capsule owner(owned, [](void* p) noexcept { delete static_cast<std::vector<double>*>(p); });
  return Array(owned->data(), {owned->size()}, owner);
}

/// The CSV text of a writer as {column name: array}, in the file's column order.
nb::dict columns(const std::string& csv) {
  Columns c = csvColumns(csv);
  nb::dict d;
  for (std::size_t k = 0; k < c.names.size(); ++k) d[text(c.names[k])] = array(std::move(c.values[k]));
  return d;
}

/// Thrown by a progress hook to stop a run; the Python error it stands for is in the hook.
struct Cancelled {};

/// The progress of one run: `lines` calls the callable (if any) with each line; both check
/// for signals (Python runs the handlers on the main thread only). A Python exception, from
/// the callable or a handler (KeyboardInterrupt), stops the run and is raised by rethrow().
class ProgressHook {
 public:
  explicit ProgressHook(nb::object callback) : callback_(std::move(callback)) {}

  Hooks hooks() {
    return {[this](const std::string& line) { call(&line); }, [this](const std::string&) { call(nullptr); }};
  }

  /// With the GIL held: the Python error that stopped the run.
  [[noreturn]] void rethrow() {
    nb::python_error e = std::move(*error_);
    error_.reset();
    throw e;
  }

 private:
  void call(const std::string* line) {
    nb::gil_scoped_acquire gil;
    if (error_) throw Cancelled{};
    try {
      if (line && !callback_.is_none()) callback_(text(*line));
      if (PyErr_CheckSignals() != 0) throw nb::python_error();
    } catch (nb::python_error& e) {
      error_.emplace(std::move(e));
      throw Cancelled{};
    }
  }

  nb::object callback_;
  std::optional<nb::python_error> error_;
};

/// Runs `work(hooks)` without the GIL; a stop by the hook raises its Python error.
template <class Work>
auto released(nb::object progress, Work&& work) {
  ProgressHook hook(std::move(progress));
  try {
    nb::gil_scoped_release unlocked;
    return work(hook.hooks());
  } catch (const Cancelled&) {
    hook.rethrow();
  }
}

/// InputError -> shaketraj.InputError (a ValueError with file, line and key).
void translateInputError(const std::exception_ptr& p, void*) {
  try {
    std::rethrow_exception(p);
  } catch (const InputError& e) {
    try {
      nb::object cls = nb::module_::import_("shaketraj._errors").attr("InputError");
      nb::object exc = cls(text(e.what()), text(e.file()), e.line(), text(e.key()));
      PyErr_SetObject(cls.ptr(), exc.ptr());
    } catch (nb::python_error&) {
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  }
}

nb::dict describe(const Description& d) {
  nb::dict params;
  const YAML::Node yaml = YAML::Load(d.yaml());
  for (auto it = yaml.begin(); it != yaml.end(); ++it) {
    const std::string key = it->first.as<std::string>();
    if (key == "name") continue;
    params[text(key)] = it->second.as<double>();
  }
  const TableSummary& s = d.summary;
  nb::list eigenvalues;
  for (const std::complex<double>& z : s.eigenvalues) eigenvalues.append(nb::cast(z));
  nb::dict derived;
  derived["oil_column_hz"] = s.oil_column_hz;
  derived["oil_column_damping"] = s.oil_column_damping;
  derived["eigenvalues"] = eigenvalues;
  derived["no_load_flow"] = s.no_load_flow;
  derived["no_load_velocity"] = s.no_load_velocity;
  derived["force_capacity"] = s.force_capacity;
  derived["max_bare_acceleration"] = s.max_bare_acceleration;
  derived["stroke"] = s.stroke;
  derived["valve_gain"] = s.valve_gain;
  derived["laminar_slope"] = s.laminar_slope;
  nb::dict out;
  out["name"] = text(d.table.name);
  out["params"] = params;
  out["derived"] = derived;
  out["yaml"] = text(d.yaml());
  out["report"] = text(d.report());
  return out;
}

nb::tuple spectrum(const nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>& a, double dt,
                   const nb::ndarray<const double, nb::ndim<1>, nb::c_contig, nb::device::cpu>& periods,
                   double damping) {
  std::vector<double> samples(a.data(), a.data() + a.shape(0));
  ResponseSpectrumOptions o;
  o.damping = damping;
  o.periods.assign(periods.data(), periods.data() + periods.shape(0));
  ResponseSpectrum s;
  {
    nb::gil_scoped_release unlocked;
    s = responseSpectrum(samples, dt, o);
  }
  return nb::make_tuple(array(std::move(s.period)), array(std::move(s.psa)), array(std::move(s.psv)),
                        array(std::move(s.sd)), array(std::move(s.sa)));
}

/// Binds `run(job, options..., hooks)` as `name(job, options..., progress)`, run without the
/// GIL (released); `args` name the arguments.
template <class... Options>
struct RunBinding {
  template <class R, class... Args>
  static void def(nb::module_& m, const char* name, R (*run)(const Job&, Options..., const Hooks&),
                  const Args&... args) {
    m.def(
        name,
        [run](Job job, Options... options, nb::object progress) {
          return released(std::move(progress), [&](const Hooks& h) { return run(job, options..., h); });
        },
        args...);
  }
};

/// The class of a solving command's run (runs.hpp): what every one of them answers.
template <class Run>
nb::class_<Run> bindRun(nb::module_& m, const char* name) {
  return nb::class_<Run>(m, name)
      .def_ro("warnings", &Run::warnings)
      .def_prop_ro("status", [](const Run& r) { return std::string(r.status()); })
      .def_prop_ro("converged", &Run::converged)
      .def_prop_ro("failed", &Run::failed)
      .def_prop_ro("failure", [](const Run& r) { return text(r.failure()); })
      .def_prop_ro("objective", &Run::objective)
      .def("summary_json", [](const Run& r) { return text(r.summaryJson()); })
      .def("columns", [](const Run& r) { return columns(r.columnsCsv()); })
      .def("report", [](const Run& r) { return text(r.report()); })
      .def("write", &Run::write, "directory"_a, "plot"_a, nb::call_guard<nb::gil_scoped_release>());
}

}  // namespace

}  // namespace shaketraj::python

NB_MODULE(_core, m) {
  using namespace shaketraj;
  using namespace shaketraj::python;
  m.doc() = "The C++ runs behind the shaketraj package (use the package, not this module).";
  m.attr("__version__") = SHAKETRAJ_VERSION;
  nb::register_exception_translator(&translateInputError);

  nb::class_<Job>(m, "Job", "A job: a file, or YAML text named `origin` in messages.")
      .def(nb::init<>())
      .def_rw("path", &Job::path)
      .def_rw("text", &Job::text)
      .def_rw("origin", &Job::origin)
      .def_rw("record_label", &Job::record_label);

  m.def("csv_columns", &columns, "csv"_a, "The columns of CSV text with a header row, as numpy arrays.");
  m.def("response_spectrum", &spectrum, "a"_a, "dt"_a, "periods"_a, "damping"_a,
        "(period, psa, psv, sd, sa) of ground acceleration `a` sampled at `dt` (Nigam-Jennings, exact between "
        "samples).");

  bindRun<SolveRun>(m, "SolveRun");
  RunBinding<>::def(m, "solve", &runSolve, "job"_a, "progress"_a.none());

  bindRun<CheckRun>(m, "CheckRun")
      .def_prop_ro("passed", [](const CheckRun& r) { return r.feasibility.verdict.pass; })
      .def_prop_ro("max_scale", [](const CheckRun& r) { return r.feasibility.max_scale; })
      .def("spectra", [](const CheckRun& r) { return columns(r.spectraCsv()); });
  RunBinding<bool>::def(m, "check", &runCheck, "job"_a, "scale_search"_a, "progress"_a.none());

  bindRun<IdentifyRun>(m, "IdentifyRun").def("table_yaml", [](const IdentifyRun& r) { return text(r.tableYaml()); });
  RunBinding<>::def(m, "identify", &runIdentify, "job"_a, "progress"_a.none());

  bindRun<IterateRun>(m, "IterateRun");
  RunBinding<>::def(m, "iterate", &runIterate, "job"_a, "progress"_a.none());

  bindRun<PeriodicJobRun>(m, "PeriodicRun").def("sweep", [](const PeriodicJobRun& r) { return columns(r.sweepCsv()); });
  RunBinding<const std::string&>::def(m, "periodic", &runPeriodic, "job"_a, "method"_a, "progress"_a.none());

  bindRun<QualifyRun>(m, "QualifyRun")
      .def_prop_ro("passed", [](const QualifyRun& r) { return r.verdict().pass; })
      .def("trajectory", [](const QualifyRun& r) { return columns(r.trajectoryCsv()); });
  RunBinding<bool>::def(m, "qualify", &runQualify, "job"_a, "level_search"_a, "progress"_a.none());

  bindRun<OnlineRun>(m, "OnlineRun").def("plans_csv", [](const OnlineRun& r) { return text(r.plansCsv()); });
  RunBinding<const std::string&, bool>::def(m, "online", &runOnline, "job"_a, "pace"_a, "floor"_a, "progress"_a.none());

  nb::class_<EmulateRun>(m, "EmulateRun")
      .def_prop_ro("failure", [](const EmulateRun& r) { return text(r.failure); })
      .def("columns", [](const EmulateRun& r) { return columns(r.columnsCsv()); })
      .def("write", &EmulateRun::write, "directory"_a, nb::call_guard<nb::gil_scoped_release>());
  m.def(
      "emulate",
      [](Job job, std::optional<std::uint64_t> seed) {
        nb::gil_scoped_release unlocked;
        return runEmulate(job, seed);
      },
      "job"_a, "noise_seed"_a.none());

  nb::class_<PrepareRun>(m, "PrepareRun")
      .def_ro("warnings", &PrepareRun::warnings)
      .def("columns", [](const PrepareRun& r) { return columns(r.columnsCsv()); })
      .def("spectra", [](const PrepareRun& r) { return columns(r.spectraCsv()); })
      .def("report", [](const PrepareRun& r) { return text(r.report()); })
      .def("write", &PrepareRun::write, "directory"_a, nb::call_guard<nb::gil_scoped_release>());
  m.def(
      "prepare",
      [](Job job) {
        nb::gil_scoped_release unlocked;
        return runPrepare(job);
      },
      "job"_a);

  m.def(
      "describe", [](Job job) { return describe(runDescribe(job)); }, "job"_a);
}
