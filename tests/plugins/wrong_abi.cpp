// A plugin "built against another skyprune": the factory symbol is there, but the ABI version it
// reports is 0. The loader must refuse it before calling the factory.
#include "control/attitude_controller.h"

extern "C" __attribute__((visibility("default"))) int skyprune_controller_abi_version() { return 0; }

extern "C" __attribute__((visibility("default"))) skyprune::control::AttitudeController*
skyprune_attitude_controller_v1(const skyprune::control::ControllerContext*, char* error, unsigned long error_size) {
  std::snprintf(error, error_size, "%s", "must not be called");
  return nullptr;
}
