// The scenario's controller sections as the control module's per-axis configs.
#pragma once

#include "control/eso.h"
#include "control/mpc.h"
#include "control/nftsm.h"
#include "control/px4_pid.h"
#include "sim/config.h"

namespace skyprune::sim {

control::EsoConfig toEsoConfig(const EsoSection& s, int axis);
control::NftsmConfig toNftsmConfig(const NftsmSection& s, int axis);
control::MpcConfig toMpcConfig(const MpcSection& s);
control::Px4PidConfig toPx4Config(const PidSection& s);

}  // namespace skyprune::sim
