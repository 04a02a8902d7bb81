// A session's data for the accelerometer's and the magnetometer's fits (core/fit/sensor_fits):
// each done step's static window as a pose, each rotating step's magnetometer readings as a
// circle (its noise estimated by the fit), and whether the session's
// source has the channels at all.
#pragma once

#include "core/fit/sensor_fits.hpp"
#include "io/session/session_store.hpp"

namespace gyrocal {

SensorInputs sensor_inputs(const SessionData& session);

}  // namespace gyrocal
