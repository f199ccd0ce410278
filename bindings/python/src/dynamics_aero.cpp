// Python bindings of flapfsi::dynamics and flapfsi::aero.
#include "bindings.hpp"

#include <flapfsi/aero/quasi_steady.hpp>
#include <flapfsi/dynamics/controllers.hpp>
#include <flapfsi/dynamics/multibody.hpp>

namespace py = pybind11;
using namespace flapfsi;

namespace flapfsi::python {

void init_dynamics(py::module_& m) {
  py::class_<dynamics::DofMask>(m, "DofMask")
      .def_static("parse", &dynamics::DofMask::parse, py::arg("spec"))
      .def_static("free6", &dynamics::DofMask::free6)
      .def_static("longitudinal", &dynamics::DofMask::longitudinal)
      .def_static("fixed", &dynamics::DofMask::fixed)
      .def("describe", &dynamics::DofMask::describe)
      .def("count_free", &dynamics::DofMask::count_free)
      .def("__repr__", [](const dynamics::DofMask& d) { return "DofMask('" + d.describe() + "')"; });

  py::class_<dynamics::BodyState>(m, "BodyState")
      .def(py::init<>())
      .def_readwrite("t_s", &dynamics::BodyState::t_s)
      .def_readwrite("p_WB", &dynamics::BodyState::p_WB)
      .def_readwrite("v_WB_W", &dynamics::BodyState::v_WB_W)
      .def_readwrite("w_WB_B", &dynamics::BodyState::w_WB_B)
      .def_property_readonly("nose_up_angle", &dynamics::BodyState::nose_up_angle)
      .def_property_readonly("R_WB", &dynamics::BodyState::R_WB);

  py::class_<dynamics::Controller, std::shared_ptr<dynamics::Controller>>(m, "Controller")
      .def("name", &dynamics::Controller::name);
  using FPC = dynamics::ForwardPitchController;
  py::class_<FPC::Params>(m, "ForwardPitchParams", "The paper's forward-flight pitch control (angles in rad).")
      .def(py::init<>())
      .def_readwrite("pitch_down_amplitude_rad", &FPC::Params::pitch_down_amplitude_rad)
      .def_readwrite("target_body_angle_rad", &FPC::Params::target_body_angle_rad)
      .def_readwrite("max_pitch_down_beats", &FPC::Params::max_pitch_down_beats)
      .def_readwrite("k_up_rad_per_mps", &FPC::Params::k_up_rad_per_mps)
      .def_readwrite("k_down_rad_per_mps", &FPC::Params::k_down_rad_per_mps)
      .def_readwrite("max_amplitude_rad", &FPC::Params::max_amplitude_rad);
  py::class_<FPC, dynamics::Controller, std::shared_ptr<FPC>>(m, "ForwardPitchController")
      .def(py::init<const FPC::Params&>(), py::arg("params"))
      .def_property_readonly("theta_a", &FPC::theta_a)
      .def_property_readonly("k_theta", &FPC::k_theta);
}

void init_aero(py::module_& m) {
  py::enum_<aero::CoefficientModel>(m, "CoefficientModel")
      .value("dickinson1999", aero::CoefficientModel::dickinson1999)
      .value("wang2004", aero::CoefficientModel::wang2004);
  py::class_<aero::QuasiSteadyParams>(m, "QuasiSteadyParams")
      .def(py::init<>())
      .def_readwrite("air_density_kgpm3", &aero::QuasiSteadyParams::air_density_kgpm3)
      .def_readwrite("coefficients", &aero::QuasiSteadyParams::coefficients)
      .def_readwrite("strips_per_wing", &aero::QuasiSteadyParams::strips_per_wing)
      .def_readwrite("rotational_force", &aero::QuasiSteadyParams::rotational_force)
      .def_readwrite("added_mass", &aero::QuasiSteadyParams::added_mass)
      .def_readwrite("body_drag_coefficient", &aero::QuasiSteadyParams::body_drag_coefficient)
      .def_readwrite("wind_W", &aero::QuasiSteadyParams::wind_W);
  py::class_<aero::AeroModel, std::shared_ptr<aero::AeroModel>>(m, "AeroModel")
      .def("name", &aero::AeroModel::name);
  py::class_<aero::QuasiSteadyModel, aero::AeroModel, std::shared_ptr<aero::QuasiSteadyModel>>(m, "QuasiSteadyModel")
      .def(py::init<const kinematics::FlyerMorphology&, const aero::QuasiSteadyParams&>(), py::arg("flyer"),
           py::arg("params") = aero::QuasiSteadyParams{});
  m.def("force_coefficients", [](aero::CoefficientModel model, double alpha) {
    const auto c = aero::force_coefficients(model, alpha);
    return py::make_tuple(c.lift, c.drag);
  }, py::arg("model"), py::arg("alpha_rad"), "(C_L, C_D) at a signed angle of attack.");
}

}  // namespace flapfsi::python
