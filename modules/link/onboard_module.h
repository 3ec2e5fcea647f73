// link.onboard — a driver in the vehicle's driver graph (schedules/vehicle_drivers.yaml, like
// io.home_store): the vehicle's end of the payload link (issue 10).
//   - Each thermal image from the payload camera is stored in the onboard SQLite store with the
//     metadata of the stack's trigger (sortie, waypoint, pose): the stack's `payload_trigger`
//     sink, so a replay never stores anything again.
//   - While the stack reports it landed (its `status` sink: charging, paused, alert or done),
//     every downlink_period_s it downlinks the pending records to the base station and takes
//     the base's commands.
//   - Commands enter the stack's input boundary (`input.command`) as io::Command with
//     authenticated = true (the link verified them), merged with the scenario's own commands,
//     so a flight with link traffic replays bit-exactly with no base station running.
// The downlink runs on the runtime's I/O facility (runtime/io_facility.h), never in a step: at
// most session_deadline_ms (10 s) in all, however the peer trickles its bytes (each silence
// ends it after timeout_ms); its result (the base's commands) is taken up at the deadline's
// tick, so the commands enter at a tick the wall clock does not decide. By hand on a vehicle
// the same session runs as `roost link downlink`.
#pragma once

#include "runtime/module.h"

namespace roost::link {

void RegisterModules(ModuleRegistry* registry);

}  // namespace roost::link
