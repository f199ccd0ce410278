// flapfsi._core: the compiled Python module, one submodule per library.
// The pure-Python package flapfsi (bindings/python/flapfsi) sits on top.
#include "bindings.hpp"

#include <flapfsi/core/error.hpp>
#include <flapfsi/core/kokkos_runtime.hpp>
#include <flapfsi/core/version.hpp>
#include <flapfsi/sim/case_config.hpp>

namespace py = pybind11;

PYBIND11_MODULE(_core, m) {
  m.doc() = "flapfsi compiled core (use the flapfsi package instead of importing this directly)";
  m.def("version", &flapfsi::version, "Version of the C++ library this module was built from.");
  m.def("kokkos_describe", [] {
    flapfsi::KokkosRuntime::ensure_initialized();
    return flapfsi::KokkosRuntime::describe();
  }, "Initialise Kokkos if needed and describe the backend.");

  // Exceptions: flapfsi.Error is the root; each also derives from the
  // matching built-in so ordinary Python handlers work.
  static py::exception<flapfsi::Error> error(m, "Error", PyExc_RuntimeError);
  // Each class derives from flapfsi.Error and the matching built-in.
  auto both = [&](PyObject* builtin) { return py::make_tuple(error, py::handle(builtin)); };
  static py::exception<flapfsi::ConfigError> config_error(m, "ConfigError", both(PyExc_ValueError));
  static py::exception<flapfsi::DimensionError> dimension_error(m, "DimensionError", both(PyExc_ValueError));
  static py::exception<flapfsi::NumericalError> numerical_error(m, "NumericalError", both(PyExc_ArithmeticError));
  static py::exception<flapfsi::NotAvailable> not_available(m, "NotAvailable", both(PyExc_NotImplementedError));
  static py::exception<flapfsi::sim::CaseError> unknown_key(
      m, "UnknownKeyError", py::make_tuple(config_error, py::handle(PyExc_KeyError)));
  static py::exception<flapfsi::sim::CaseError> wrong_type(
      m, "CaseTypeError", py::make_tuple(config_error, py::handle(PyExc_TypeError)));
  static py::exception<flapfsi::sim::CaseError> case_file(
      m, "CaseFileError", py::make_tuple(config_error, py::handle(PyExc_OSError)));
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const flapfsi::sim::CaseError& e) {
      using K = flapfsi::sim::CaseError::Kind;
      switch (e.kind()) {
        case K::unknown_key: unknown_key(e.message().c_str()); break;
        case K::wrong_type: wrong_type(e.message().c_str()); break;
        case K::io: case_file(e.message().c_str()); break;
        default: config_error(e.message().c_str()); break;
      }
    } catch (const flapfsi::DimensionError& e) {
      dimension_error(e.message().c_str());
    } catch (const flapfsi::ConfigError& e) {
      config_error(e.message().c_str());
    } catch (const flapfsi::NumericalError& e) {
      numerical_error(e.message().c_str());
    } catch (const flapfsi::NotAvailable& e) {
      not_available(e.message().c_str());
    } catch (const flapfsi::Error& e) {
      error(e.message().c_str());
    }
  });

  py::module_ kinematics_m = m.def_submodule("kinematics", "wing kinematics and flyer morphology");
  flapfsi::python::init_kinematics(kinematics_m);
  py::module_ dynamics_m = m.def_submodule("dynamics", "multibody free-flight dynamics");
  flapfsi::python::init_dynamics(dynamics_m);
  py::module_ aero_m = m.def_submodule("aero", "aerodynamic models");
  flapfsi::python::init_aero(aero_m);
  py::module_ sim_m = m.def_submodule("sim", "simulations, case files, hover trim");
  flapfsi::python::init_sim(sim_m);
}
