#include "python_controller.h"

#include "sim/simulation.h"

#include <cmath>
#include <cstring>
#include <stdexcept>

namespace py = pybind11;

namespace skyprune::python {

namespace {

/// A read-only float64 view of data (shape), kept alive by owner.
py::array view(double* data, std::initializer_list<py::ssize_t> shape, const py::capsule& owner) {
  py::array a(py::dtype::of<double>(), std::vector<py::ssize_t>(shape), data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

void copy3(double* to, const Eigen::Vector3d& from) {
  to[0] = from[0];
  to[1] = from[1];
  to[2] = from[2];
}

std::string shapeText(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) {
    s += std::to_string(a.shape(i));
    if (a.ndim() == 1 || i + 1 < a.ndim()) s += a.ndim() == 1 ? "," : ", ";
  }
  return s + ")";
}

constexpr const char* kExpected = "expected 3 body torques in N m (a sequence or an array of shape (3,))";

}  // namespace

// ---------------------------------------------------------------- Observation

Observation::Observation() : buf_(new ObservationBuffers{}) {
  const py::capsule owner(buf_, [](void* p) { delete static_cast<ObservationBuffers*>(p); });
  ObservationBuffers& b = *buf_;
  q_wxyz = view(b.q_wxyz, {4}, owner);
  attitude_rad = view(b.attitude_rad, {3}, owner);
  gyro_B_radps = view(b.gyro_B_radps, {3}, owner);
  rate_radps = view(b.rate_radps, {3}, owner);
  reference_rad = view(b.reference_rad, {3}, owner);
  reference_rate_radps = view(b.reference_rate_radps, {3}, owner);
  reference_accel_radps2 = view(b.reference_accel_radps2, {3}, owner);
  inertia_kgm2 = view(b.inertia_kgm2, {3, 3}, owner);
  principal_inertia_kgm2 = view(b.principal_inertia_kgm2, {3}, owner);
  torque_limit_Nm = view(b.torque_limit_Nm, {3}, owner);
  torque_centre_Nm = view(b.torque_centre_Nm, {3}, owner);
  applied_torque_B_Nm = view(b.applied_torque_B_Nm, {3}, owner);
  unallocated_torque_B_Nm = view(b.unallocated_torque_B_Nm, {3}, owner);
  eso_rate_radps = view(b.eso_rate_radps, {3}, owner);
  eso_disturbance_radps2 = view(b.eso_disturbance_radps2, {3}, owner);
}

void Observation::fill(const control::AttitudeObservation& o, const sim::Simulation* sim) {
  ObservationBuffers& b = *buf_;
  t_s = o.t_s;
  dt_s = o.dt_s;
  b.q_wxyz[0] = o.q_WB.w();
  b.q_wxyz[1] = o.q_WB.x();
  b.q_wxyz[2] = o.q_WB.y();
  b.q_wxyz[3] = o.q_WB.z();
  copy3(b.attitude_rad, o.attitude_rad);
  copy3(b.gyro_B_radps, o.gyro_B_radps);
  copy3(b.rate_radps, o.rate_radps);
  copy3(b.reference_rad, o.reference_rad);
  copy3(b.reference_rate_radps, o.reference_rate_radps);
  copy3(b.reference_accel_radps2, o.reference_accel_radps2);
  copy3(b.principal_inertia_kgm2, o.inertia_kgm2);
  b.inertia_kgm2[0] = o.inertia_kgm2[0];  // the off-diagonal entries stay 0: principal axes
  b.inertia_kgm2[4] = o.inertia_kgm2[1];
  b.inertia_kgm2[8] = o.inertia_kgm2[2];
  copy3(b.torque_limit_Nm, o.torque_limit_Nm);
  copy3(b.torque_centre_Nm, o.torque_centre_Nm);
  copy3(b.applied_torque_B_Nm, o.applied_torque_B_Nm);
  copy3(b.unallocated_torque_B_Nm, o.unallocated_torque_B_Nm);
  copy3(b.eso_rate_radps, o.eso_rate_radps);
  copy3(b.eso_disturbance_radps2, o.eso_disturbance_radps2);
  contact_sensed = o.contact_sensed;
  contact_weight = o.contact_weight;
  const cutting::CutStatus* cut = sim ? sim->cutStatus() : nullptr;
  saw_contact = cut && cut->contact;
  cut_depth_m = cut ? cut->depth_m : 0.0;
  cut_diameter_m = cut ? cut->diameter_m : 0.0;
  blade_speed_radps = cut ? cut->blade_speed_radps : 0.0;
  // The single cut's phase index (a job's phases are numbered otherwise: -1 there, as documented).
  cut_phase = sim && sim->scenario().mission.type == "cut" && sim->state().phase_index ? *sim->state().phase_index : -1;
}

// ---------------------------------------------------------------- PythonController

PythonController::PythonController(py::object controller) : object_(std::move(controller)) {
  if (py::hasattr(object_, "update")) {
    update_ = object_.attr("update");
  } else if (PyCallable_Check(object_.ptr())) {
    update_ = object_;
  }
  if (!update_ || !PyCallable_Check(update_.ptr())) {
    throw py::type_error("controller: expected an object with update(obs) -> 3 body torques (N m), or a callable; got " +
                         std::string(py::str(py::type::handle_of(object_).attr("__name__"))));
  }
  if (py::hasattr(object_, "reset") && PyCallable_Check(object_.attr("reset").ptr())) reset_ = object_.attr("reset");
  if (py::hasattr(object_, "uses_observer")) uses_observer_ = py::bool_(object_.attr("uses_observer"));
  observation_object_ = py::cast(std::make_unique<Observation>());
  observation_ = observation_object_.cast<Observation*>();
}

PythonController::~PythonController() {
  // The Python references go with the GIL held (the simulation may be destroyed from C++ code
  // that runs without it).
  py::gil_scoped_acquire gil;
  interrupt_.reset();
  observation_object_ = py::object();
  reset_ = py::object();
  update_ = py::object();
  object_ = py::object();
}

void PythonController::reset(const control::AttitudeObservation& obs) {
  if (!reset_) return;
  py::gil_scoped_acquire gil;
  observation_->fill(obs, sim_);
  PyObject* r = PyObject_CallOneArg(reset_.ptr(), observation_object_.ptr());
  if (r == nullptr) fail("reset");
  Py_DECREF(r);
}

Eigen::Vector3d PythonController::update(const control::AttitudeObservation& obs) {
  py::gil_scoped_acquire gil;
  observation_->fill(obs, sim_);
  PyObject* r = PyObject_CallOneArg(update_.ptr(), observation_object_.ptr());
  if (r == nullptr) fail("update");
  const py::object result = py::reinterpret_steal<py::object>(r);
  try {
    return torqueFromPython(result, "returned");
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string("update() ") + e.what());
  }
}

void PythonController::fail(const char* method) {
  py::error_already_set e;  // fetches (and clears) the Python error
  if (e.matches(PyExc_KeyboardInterrupt) || e.matches(PyExc_SystemExit)) {
    const std::string what = py::str(py::type::handle_of(e.value()).attr("__name__"));
    interrupt_.emplace(e);
    throw std::runtime_error(std::string(method) + "() interrupted (" + what + ")");
  }
  throw std::runtime_error(std::string(method) + "() raised an exception:\n" + formatPythonError(e));
}

std::optional<py::error_already_set> PythonController::takeInterrupt() {
  if (!interrupt_) return std::nullopt;
  std::optional<py::error_already_set> e(std::move(*interrupt_));
  interrupt_.reset();
  return e;
}

// ---------------------------------------------------------------- helpers

Eigen::Vector3d torqueFromPython(py::handle r, const char* verb) {
  const std::string v = verb;
  Eigen::Vector3d tau;
  if (r.is_none()) throw std::runtime_error(v + " None: " + kExpected);
  if (py::isinstance<py::array_t<double>>(r)) {
    // The common case, without a copy: a float64 array of shape (3,).
    const auto a = py::reinterpret_borrow<py::array>(r);
    if (a.ndim() != 1 || a.shape(0) != 3) {
      throw std::runtime_error(v + " an array of shape " + shapeText(a) + ": " + kExpected);
    }
    const char* data = static_cast<const char*>(a.data());
    for (int i = 0; i < 3; ++i) std::memcpy(&tau[i], data + i * a.strides(0), sizeof(double));
  } else if ((PyTuple_Check(r.ptr()) || PyList_Check(r.ptr())) && PySequence_Fast_GET_SIZE(r.ptr()) == 3) {
    for (int i = 0; i < 3; ++i) {
      tau[i] = PyFloat_AsDouble(PySequence_Fast_GET_ITEM(r.ptr(), i));
      if (tau[i] == -1.0 && PyErr_Occurred()) {
        PyErr_Clear();
        throw std::runtime_error(v + " a sequence whose item " + std::to_string(i) + " is not a number: " +
                                 kExpected);
      }
    }
  } else {
    const auto a = py::array_t<double, py::array::forcecast>::ensure(r);
    if (!a) {
      PyErr_Clear();
      throw std::runtime_error(v + " a " + std::string(py::str(py::type::handle_of(r).attr("__name__"))) + ": " +
                               kExpected);
    }
    if (a.ndim() != 1 || a.shape(0) != 3) {
      throw std::runtime_error(v + " " + std::string(a.ndim() == 0 ? "a scalar" : "shape " + shapeText(a)) +
                               ": " + kExpected);
    }
    for (int i = 0; i < 3; ++i) tau[i] = a.at(i);
  }
  if (!tau.allFinite()) {
    throw std::runtime_error(v + " a non-finite torque [" + std::string(py::repr(py::float_(tau[0]))) + ", " +
                             std::string(py::repr(py::float_(tau[1]))) + ", " +
                             std::string(py::repr(py::float_(tau[2]))) + "] N m");
  }
  return tau;
}

std::string formatPythonError(const py::error_already_set& e) {
  try {
    const py::object trace = e.trace() ? py::object(e.trace()) : py::object(py::none());
    const py::list lines = py::module_::import("traceback").attr("format_exception")(e.type(), e.value(), trace);
    std::string text;
    for (const py::handle line : lines) text += line.cast<std::string>();
    while (!text.empty() && text.back() == '\n') text.pop_back();
    return text;
  } catch (const py::error_already_set&) {
    return e.what();  // the traceback module itself failed: pybind11's own summary
  }
}

}  // namespace skyprune::python
