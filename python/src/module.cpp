// lookaround._core: the Python module's C++ half. Exceptions are translated by type (the C++
// message kept), every geometry's classes are registered, and run_experiment runs an example
// program's body without the GIL, Ctrl-C turned into a stop request the episode loop honours.
#include <pybind11/stl.h>

#include <csignal>
#include <lookaround/core/stop.hpp>
#include <lookaround/geometry/action_space.hpp>

#include "common.hpp"

namespace lookaround::python {

void bind_sun360(py::module_& m);
void bind_modelnet(py::module_& m);
void bind_sun360_16(py::module_& m);
void bind_modelnet_16(py::module_& m);

#ifdef LOOKAROUND_PYTHON_EXPERIMENT
/// experiment.cpp: the example program `name`'s body with these flags; each run's folder and
/// results.json text.
std::vector<std::pair<std::string, std::string>> run_example_program(
    const std::string& name, const std::vector<std::string>& args);
#endif

namespace {

extern "C" void on_sigint(int) {
  request_stop();
}

/// While alive on the main thread, SIGINT asks the C++ loops to stop instead of waiting for the
/// interpreter, which runs Python's handler only once the call returns.
class SigintToStop {
 public:
  SigintToStop() {
    clear_stop_request();
    const auto threading = py::module_::import("threading");
    active_ = threading.attr("current_thread")().is(threading.attr("main_thread")());
    if (!active_) return;
    struct sigaction sa {};
    sa.sa_handler = on_sigint;
    sigemptyset(&sa.sa_mask);
    sigaction(SIGINT, &sa, &old_);
  }
  ~SigintToStop() {
    if (active_) sigaction(SIGINT, &old_, nullptr);
    clear_stop_request();
  }
  SigintToStop(const SigintToStop&) = delete;
  SigintToStop& operator=(const SigintToStop&) = delete;

 private:
  bool active_ = false;
  struct sigaction old_ {};
};

py::list run_experiment(const std::string& name, const std::vector<std::string>& args) {
#ifdef LOOKAROUND_PYTHON_EXPERIMENT
  if (name != "sun360" && name != "modelnet")
    throw BadValue("run_experiment: no experiment named '" + name + "' (sun360, modelnet)");
  std::vector<std::pair<std::string, std::string>> runs;
  {
    SigintToStop guard;
    py::gil_scoped_release release;
    runs = run_example_program(name, args);  // StopRequested: KeyboardInterrupt
  }
  py::list out;
  for (const auto& [folder, json] : runs) out.append(py::make_tuple(folder, json));
  return out;
#else
  (void)args;
  throw std::runtime_error("run_experiment('" + name +
                           "'): this build of the module has no experiments (they need "
                           "libcli11-dev and libstb-dev, as the example programs do)");
#endif
}

}  // namespace
}  // namespace lookaround::python

PYBIND11_MODULE(_core, m) {
  using namespace lookaround;
  using namespace lookaround::python;
  m.doc() = "lookaround's C++ environment, model, agent and protocol (see lookaround/__init__.py)";
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const FileNotFound& e) {
      PyErr_SetString(PyExc_FileNotFoundError, e.what());
    } catch (const StopRequested& e) {
      PyErr_SetString(PyExc_KeyboardInterrupt, e.what());
    } catch (const std::out_of_range& e) {  // the library's bad indices and names: arguments
      PyErr_SetString(PyExc_ValueError, e.what());
    }
  });
  py::list geometries;
#ifdef LOOKAROUND_PYTHON_BIND_sun360
  bind_sun360(m);
  geometries.append("sun360");
#endif
#ifdef LOOKAROUND_PYTHON_BIND_modelnet
  bind_modelnet(m);
  geometries.append("modelnet");
#endif
#ifdef LOOKAROUND_PYTHON_BIND_sun360_16
  bind_sun360_16(m);
  geometries.append("sun360_16");
#endif
#ifdef LOOKAROUND_PYTHON_BIND_modelnet_16
  bind_modelnet_16(m);
  geometries.append("modelnet_16");
#endif
  py::list motions;
  for (int a = 0; a < paper_actions::size; ++a) {
    const Motion d = paper_actions::motion(a);
    motions.append(py::make_tuple(d.elevation, d.azimuth));
  }
  m.attr("action_motions") = motions;
  m.attr("geometries") = py::tuple(geometries);
#ifdef LOOKAROUND_PYTHON_EXPERIMENT
  m.attr("has_experiments") = true;
#else
  m.attr("has_experiments") = false;
#endif
  m.def("run_experiment", &run_experiment, py::arg("name"), py::arg("args"));
}
