// Everything in flapfsi::core.
#pragma once

#include "flapfsi/core/error.hpp"
#include "flapfsi/core/kokkos_runtime.hpp"
#include "flapfsi/core/log.hpp"
#include "flapfsi/core/rotation.hpp"
#include "flapfsi/core/transform.hpp"
#include "flapfsi/core/types.hpp"
#include "flapfsi/core/units.hpp"
#include "flapfsi/core/version.hpp"
