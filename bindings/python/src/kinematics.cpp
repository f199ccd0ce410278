// Python bindings of flapfsi::kinematics.
#include "bindings.hpp"

#include <flapfsi/kinematics/flapping.hpp>
#include <flapfsi/kinematics/morphology.hpp>

namespace py = pybind11;
using namespace flapfsi;
using namespace flapfsi::kinematics;

namespace flapfsi::python {

namespace {
std::vector<double> as_vector(const py::array_t<double>& a, const char* name) {
  check_shape(a, name, -1);
  auto r = a.unchecked<1>();
  std::vector<double> v(static_cast<std::size_t>(r.shape(0)));
  for (py::ssize_t i = 0; i < r.shape(0); ++i) v[static_cast<std::size_t>(i)] = r(i);
  return v;
}

py::array_t<double> rows3(const std::vector<Vec3>& v) {
  py::array_t<double> out({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto w = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int k = 0; k < 3; ++k) w(static_cast<py::ssize_t>(i), k) = v[i][k];
  return out;
}
}  // namespace

void init_kinematics(py::module_& m) {
  py::enum_<WingSide>(m, "WingSide").value("left", WingSide::left).value("right", WingSide::right);
  py::enum_<PathShape>(m, "PathShape")
      .value("planar", PathShape::planar)
      .value("oval", PathShape::oval)
      .value("u_shaped", PathShape::u_shaped)
      .value("figure_eight", PathShape::figure_eight);
  m.def("parse_path_shape", [](const std::string& s) { return parse_path_shape(s); });

  py::class_<StrokeParameters>(m, "StrokeParameters", "Controller-facing stroke parameters (angles in rad).")
      .def(py::init<>())
      .def_readwrite("stroke_amplitude", &StrokeParameters::stroke_amplitude)
      .def_readwrite("stroke_mean", &StrokeParameters::stroke_mean)
      .def_readwrite("elevation_mean", &StrokeParameters::elevation_mean)
      .def_readwrite("elevation_amplitude", &StrokeParameters::elevation_amplitude)
      .def_readwrite("path", &StrokeParameters::path)
      .def_readwrite("twist_mean", &StrokeParameters::twist_mean)
      .def_readwrite("twist_amplitude", &StrokeParameters::twist_amplitude);

  py::class_<FourierSeries>(m, "FourierSeries",
                            "mean + sum_k cos[k-1] cos(2 pi k tau) + sin[k-1] sin(2 pi k tau), tau in wingbeats")
      .def(py::init([](double mean, const py::array_t<double>& c, const py::array_t<double>& s,
                       const std::string& name) {
             return FourierSeries(mean, as_vector(c, "cos coefficients"), as_vector(s, "sin coefficients"), name);
           }),
           py::arg("mean"), py::arg("cos"), py::arg("sin"), py::arg("name") = "fourier series")
      .def("evaluate",
           [](const FourierSeries& f, const py::array_t<double>& tau) {
             const std::vector<double> t = as_vector(tau, "tau");
             std::vector<double> v(t.size()), d1(t.size()), d2(t.size());
             for (std::size_t i = 0; i < t.size(); ++i) {
               const SeriesValue e = f.evaluate(t[i]);
               v[i] = e.value;
               d1[i] = e.d1;
               d2[i] = e.d2;
             }
             return py::make_tuple(to_numpy(std::move(v)), to_numpy(std::move(d1)), to_numpy(std::move(d2)));
           },
           py::arg("tau"), "Value and first and second derivatives per wingbeat at each tau.")
      .def_property_readonly("order", &FourierSeries::order)
      .def_property_readonly("mean", &FourierSeries::mean);

  py::class_<WingAngleLaw>(m, "WingAngleLaw")
      .def(py::init<>())
      .def_readwrite("stroke", &WingAngleLaw::stroke)
      .def_readwrite("elevation", &WingAngleLaw::elevation)
      .def_readwrite("twist", &WingAngleLaw::twist);
  m.def("make_law", &make_law, py::arg("stroke"));
  m.def("paper_law", &paper_law, py::arg("stroke_amplitude"), py::arg("theta0"), py::arg("theta_a1"),
        py::arg("theta_b1"), py::arg("theta_a2"), py::arg("theta_b2"));

  py::class_<WingPlanform>(m, "WingPlanform")
      .def_static("from_outline",
                  [](const py::array_t<double>& pts) {
                    check_shape(pts, "outline", 2);
                    auto r = pts.unchecked<2>();
                    Outline2 o(r.shape(0), 2);
                    for (py::ssize_t i = 0; i < r.shape(0); ++i) o.row(i) << r(i, 0), r(i, 1);
                    return WingPlanform::from_outline(o);
                  },
                  py::arg("outline"), "Outline (N, 2): x chordwise, y spanwise, metres.")
      .def_static("from_chord_distribution",
                  [](double L, const py::array_t<double>& r, const py::array_t<double>& c, double x0) {
                    return WingPlanform::from_chord_distribution(L, as_vector(r, "r_hat"), as_vector(c, "chord_m"), x0);
                  },
                  py::arg("length_m"), py::arg("r_hat"), py::arg("chord_m"), py::arg("pitch_axis_fraction") = 0.25)
      .def_static("hawkmoth_like", &WingPlanform::hawkmoth_like, py::arg("length_m"), py::arg("mean_chord_m"),
                  py::arg("r1_hat") = 0.45, py::arg("stations") = 41)
      .def_static("rectangle", &WingPlanform::rectangle, py::arg("length_m"), py::arg("chord_m"),
                  py::arg("pitch_axis_fraction") = 0.25)
      .def_property_readonly("length", &WingPlanform::length)
      .def_property_readonly("area", &WingPlanform::area)
      .def_property_readonly("mean_chord", &WingPlanform::mean_chord)
      .def("radius_hat", &WingPlanform::radius_hat, py::arg("k"))
      .def("outline", [](const WingPlanform& p) { return MatX(p.outline()); });

  py::class_<WingMorphology>(m, "WingMorphology")
      .def_readwrite("planform", &WingMorphology::planform)
      .def_readwrite("mass_kg", &WingMorphology::mass_kg)
      .def_readwrite("thickness_m", &WingMorphology::thickness_m);

  py::class_<FlyerMorphology>(m, "FlyerMorphology")
      .def_readwrite("name", &FlyerMorphology::name)
      .def_readwrite("wing", &FlyerMorphology::wing)
      .def_readwrite("frequency_hz", &FlyerMorphology::frequency_hz)
      .def_readwrite("body_angle_hover_rad", &FlyerMorphology::body_angle_hover_rad)
      .def_readwrite("stroke_plane_angle_rad", &FlyerMorphology::stroke_plane_angle_rad)
      .def_readwrite("hover_stroke", &FlyerMorphology::hover_stroke)
      .def_readwrite("p_BH_left", &FlyerMorphology::p_BH_left)
      .def_property_readonly("body_mass_kg", [](const FlyerMorphology& f) { return f.body.mass_kg; })
      .def_property_readonly("total_mass", &FlyerMorphology::total_mass)
      .def_property_readonly("wing_mass_ratio", &FlyerMorphology::wing_mass_ratio)
      .def("with_wing_mass_ratio", &FlyerMorphology::with_wing_mass_ratio, py::arg("ratio"));
  m.def("macroglossum_stellatarum", &macroglossum_stellatarum,
        "The reference paper's hummingbird hawkmoth (see docs/method.md for every value).");

  py::class_<FlappingKinematics, std::shared_ptr<FlappingKinematics>>(m, "FlappingKinematics")
      .def(py::init([](const FlyerMorphology& f, const StrokeParameters& sp, double response) {
             FlappingConfig c = f.flapping_config();
             c.response_time_beats = response;
             auto k = std::make_shared<FlappingKinematics>(c, make_law(sp));
             k->remember_parameters(sp);
             return k;
           }),
           py::arg("flyer"), py::arg("stroke"), py::arg("response_time_beats") = 0.1)
      .def("phase", &FlappingKinematics::phase, py::arg("t_s"))
      .def("set_parameters",
           [](FlappingKinematics& k, const StrokeParameters& sp, double t) { k.set_parameters(sp, t); },
           py::arg("stroke"), py::arg("t_s"))
      .def("angles",
           [](const FlappingKinematics& k, WingSide side, const py::array_t<double>& t_s) {
             const std::vector<double> t = as_vector(t_s, "t_s");
             std::vector<Vec3> a, r, acc;
             for (double ti : t) {
               const WingAngles w = k.angles(side, ti);
               a.push_back(w.angles);
               r.push_back(w.rates);
               acc.push_back(w.accels);
             }
             py::dict d;
             d["angles"] = rows3(a);
             d["rates"] = rows3(r);
             d["accels"] = rows3(acc);
             return d;
           },
           py::arg("side"), py::arg("t_s"),
           "Euler angles (phi, theta, psi) in rad and their time derivatives, arrays (N, 3).")
      .def("tip_path_B",
           [](const FlappingKinematics& k, WingSide side, const py::array_t<double>& t_s, double length_m) {
             const std::vector<double> t = as_vector(t_s, "t_s");
             const Vec3 tip(0.0, side == WingSide::left ? length_m : -length_m, 0.0);
             std::vector<Vec3> p;
             for (double ti : t) p.push_back(k.point_B(side, ti, tip) - k.hinge_B(side));
             return rows3(p);
           },
           py::arg("side"), py::arg("t_s"), py::arg("length_m"),
           "Wing-tip positions relative to the wing root in the body frame, (N, 3).");
}

}  // namespace flapfsi::python
