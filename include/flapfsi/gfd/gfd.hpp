// Everything in flapfsi::gfd.
#pragma once

#include "flapfsi/gfd/builder.hpp"
#include "flapfsi/gfd/cartesian.hpp"
#include "flapfsi/gfd/least_squares.hpp"
#include "flapfsi/gfd/neighbours.hpp"
#include "flapfsi/gfd/rigid.hpp"
#include "flapfsi/gfd/stencil.hpp"
#include "flapfsi/gfd/taylor_basis.hpp"
